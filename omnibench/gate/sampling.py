"""The sampling part of a rate's gate tolerance: how far a rerun may move a rate measured on few units.

A rate measured on ``n`` independent units (objects, or blocks of 1 s of frames:
:mod:`omnibench.evaluation.units`) moves between two runs that differ only in chance (another
seed of a scene's noise, another draw of its traffic) by about ``sqrt(2)`` times its standard
error. The gate allows a worsening of

    ``max(abs + rel·|baseline|,  z · sqrt(2 · p̃ (1 - p̃) / n))``,  ``p̃ = (n·p + 1) / (n + 2)``

for a rate ``p`` of the baseline on ``n`` units (``docs/gate.md``, Tolerances): the fixed
tolerance is the floor, and the binomial standard error of the difference of two independent
measurements (one unit counted as one trial, the conservative reading of correlated frames,
as for the intervals: docs/metrics.md, Intervals) takes over where the count is small. The
"plus two" estimate ``p̃`` keeps the error above zero at a rate of 0 or 1, where a few units
say little. ``z`` is :data:`SAMPLING_Z`. On 3 objects a rate of 0.92 may fall by 0.69; on
100 objects by 0.08; on 10 000 the one-point floor holds.
"""

from __future__ import annotations

import math

#: Normal quantile of the sampling tolerance (a worsening beyond it has a one-sided chance below 2.5 %).
SAMPLING_Z = 1.96


def sampling_tolerance(rate: float, units: int, z: float = SAMPLING_Z) -> float:
    """``z · sqrt(2 · p̃ (1 - p̃) / units)`` with ``p̃ = (units · rate + 1) / (units + 2)`` (module docstring).

    Parameters
    ----------
    rate : float
        The baseline's rate (``0 <= rate <= 1``).
    units : int
        Independent units behind it; 0 (unknown) gives 0.
    z : float
        Normal quantile.

    Returns
    -------
    float
        The tolerated worsening in the rate's unit; 0 without units or with a NaN rate.
    """
    if units <= 0 or not math.isfinite(rate):
        return 0.0
    p = (units * min(1.0, max(0.0, rate)) + 1.0) / (units + 2.0)
    return z * math.sqrt(2.0 * p * (1.0 - p) / units)


def allowed_worsening(fixed: float, rate: float, units: int, *, scaled: bool = True) -> float:
    """The larger of the fixed tolerance and the sampling tolerance (``scaled``), else the fixed one."""
    return max(fixed, sampling_tolerance(rate, units)) if scaled else fixed
