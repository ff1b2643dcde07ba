"""One look per method across every figure of a report, readable in greyscale.

Each method gets a colour (Okabe-Ito, colour-blind safe), a marker and a line style, so
curves stay distinguishable when printed in black and white. The paper's methods keep
fixed slots (``proposed`` is always the first style, Con1-Con3 the next three) and
other methods take the following slots in the order given, so a method looks the same
in all figures of a report and in comparisons of runs with the same methods.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from omnibench.reporting.reference import PAPER_METHODS, paper_method_key

_COLOURS = ("#000000", "#E69F00", "#56B4E9", "#009E73", "#D55E00", "#0072B2", "#CC79A7", "#F0E442")
_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
_LINESTYLES = ("-", "--", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1, 1, 1)), (0, (1, 2)), (0, (8, 2, 2, 2)))
_PAPER_SLOT = {"proposed": 0, "con1": 1, "con2": 2, "con3": 3}
#: Line and hatch used for the paper's values wherever they are drawn (reference, not measured).
REFERENCE_COLOUR = "#7f7f7f"
REFERENCE_LINESTYLE = (0, (2, 2))
HATCHES = ("", "//", "\\\\", "xx", "..", "++", "--", "oo")


@dataclass(frozen=True)
class MethodStyle:
    """Colour, marker and line style of one method."""

    colour: str
    marker: str
    linestyle: str | tuple
    hatch: str

    def line_kwargs(self) -> dict:
        """Keyword arguments for ``Axes.plot`` / ``Axes.errorbar``."""
        return {"color": self.colour, "marker": self.marker, "linestyle": self.linestyle, "markersize": 6,
                "markerfacecolor": "white" if self.marker in ("o", "s", "D") else self.colour,
                "markeredgecolor": self.colour, "linewidth": 1.6}


class MethodStyles:
    """Styles of a fixed set of methods.

    Parameters
    ----------
    methods : sequence of (label, component name)
        Every method the report shows: the label used in tables and the registered
        component name (which decides whether it is one of the paper's methods).
    """

    def __init__(self, methods: Iterable[tuple[str, str]]) -> None:
        methods = list(dict.fromkeys(methods))
        slots: dict[str, int] = {}
        taken: set[int] = set()
        for label, name in methods:
            key = paper_method_key(name) or paper_method_key(label)
            if key is not None and _PAPER_SLOT[key] not in taken:
                slots[label] = _PAPER_SLOT[key]
                taken.add(slots[label])
        order = itertools.chain(range(len(PAPER_METHODS), len(_COLOURS)), range(len(PAPER_METHODS)),
                                itertools.count(len(_COLOURS)))
        free = (i for i in order if i not in taken)
        for label, _ in methods:
            if label not in slots:
                slots[label] = next(free)
        self._slots = slots
        self.labels: tuple[str, ...] = tuple(sorted(slots, key=lambda lab: slots[lab]))

    def __getitem__(self, label: str) -> MethodStyle:
        slot = self._slots.get(label)
        if slot is None:
            raise KeyError(f"no style for method {label!r}")
        return MethodStyle(_COLOURS[slot % len(_COLOURS)], _MARKERS[slot % len(_MARKERS)],
                           _LINESTYLES[slot % len(_LINESTYLES)], HATCHES[slot % len(HATCHES)])

    def ordered(self, labels: Sequence[str]) -> list[str]:
        """``labels`` in style order (paper's methods first), unknown labels last in their order."""
        known = [lab for lab in self.labels if lab in labels]
        return known + [lab for lab in labels if lab not in self._slots]

