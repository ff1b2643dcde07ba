"""Ground-distance bins of the detection rate: ``[lo_m, hi_m)`` metres, named ``"5-10"`` ([P] Sec. V-B, Fig. 16).

The bins and their edges are reconstructions (RECON, ``docs/metrics.md``, ``detection_rate[class][bin]``). A
finite bin is a :class:`DistanceBin`; its :attr:`~DistanceBin.label` is its key in the
``detection_rate`` and ``motion_detection_rate`` sections of ``metrics.json``, and
:meth:`DistanceBin.parse` reads such a key back. The other keys of those sections are no
finite bin: ``all`` (every bin pooled), ``unknown`` (no distance), ``<5`` and ``>=35``
(below the first edge, beyond the last one), ``-`` (a motion state over all distances).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True, slots=True, order=True)
class DistanceBin:
    """A finite ground-distance bin ``[lo_m, hi_m)``, metres; ordered nearest first.

    Parameters
    ----------
    lo_m, hi_m : float
        Lower (included) and upper (excluded) edge, ``0 <= lo_m < hi_m``, both finite.
    """

    lo_m: float
    hi_m: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.lo_m) and math.isfinite(self.hi_m) and 0 <= self.lo_m < self.hi_m):
            raise ValueError(f"a distance bin needs finite edges 0 <= lo < hi, not {self.lo_m!r}, {self.hi_m!r}")

    @property
    def label(self) -> str:
        """The bin's key in ``metrics.json``: ``"5-10"``, ``"12.5-15"``."""
        return f"{self.lo_m:g}-{self.hi_m:g}"

    @classmethod
    def parse(cls, label: str) -> DistanceBin | None:
        """The bin whose :attr:`label` is ``label``; None for every other key (``all``, ``unknown``, ``>=35`` ...)."""
        lo, sep, hi = label.partition("-")
        if not sep:
            return None
        try:
            found = cls(float(lo), float(hi))
        except ValueError:
            return None
        return found if found.label == label else None


def bins_of(edges: Sequence[float]) -> list[DistanceBin]:
    """The finite bins between consecutive ``edges`` (increasing, metres), nearest first."""
    return [DistanceBin(float(a), float(b)) for a, b in zip(edges[:-1], edges[1:], strict=True)]
