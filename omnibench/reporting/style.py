"""One look per method across every figure of a report, readable in greyscale.

Each method gets a colour (Okabe-Ito, colour-blind safe), a marker and a line style, so
curves stay distinguishable when printed in black and white. The paper's methods keep
fixed slots (``proposed`` is always the first style, Con1-Con3 the next three) and
other methods take the following slots in the order given, so a method looks the same
in all figures of a report and in comparisons of runs with the same methods. Each
detector + tracker pipeline gets a look of its own (:func:`pipeline_styles`), distinct from
the other pipelines in colour, marker and line style, so two trackers on one detector are
never drawn alike (``docs/report.md``, Figures).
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
#: Colours of the detector + tracker pipelines, in the order they are handed out (no yellow: thin lines vanish).
_PIPELINE_COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#000000", "#E69F00", "#56B4E9", "#882255")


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
        paper: set[str] = set()
        for label, name in methods:
            key = paper_method_key(name) or paper_method_key(label)
            if key is not None:
                paper.add(label)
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
        #: The methods that reproduce one of [P]'s (``proposed``, Con1-Con3), in style order.
        self.paper: tuple[str, ...] = tuple(lab for lab in self.labels if lab in paper)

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



def pipeline_styles(pairs: Iterable[tuple[str, str]], styles: MethodStyles) -> dict[tuple[str, str], MethodStyle]:
    """A distinct look for every (detector label, tracker label) pipeline.

    Pipelines are ordered by their detector's style order, then by tracker label, and take the
    colours of :data:`_PIPELINE_COLOURS` with the markers and line styles of the method slots in
    that order, so the same pipelines look the same whatever order their rows come in.

    Parameters
    ----------
    pairs : iterable of (str, str)
        ``(detector label, tracker label)`` of every pipeline a figure draws.
    styles : MethodStyles
        The report's method styles (they give the detectors' order).
    """
    unique = list(dict.fromkeys(pairs))
    order = {label: i for i, label in enumerate(styles.ordered(list(dict.fromkeys(d for d, _ in unique))))}
    ranked = sorted(unique, key=lambda p: (order[p[0]], p[1]))
    return {pair: MethodStyle(_PIPELINE_COLOURS[i % len(_PIPELINE_COLOURS)], _MARKERS[i % len(_MARKERS)],
                              _LINESTYLES[i % len(_LINESTYLES)], HATCHES[i % len(HATCHES)])
            for i, pair in enumerate(ranked)}
