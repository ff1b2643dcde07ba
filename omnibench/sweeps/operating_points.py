"""Detection rate at a given FP rate, read off a method's Pareto front in (FP rate, DR) (``docs/sweeps.md``).

[P] Table 1 gives each method one FP rate (Con 1 11.3 %, Con 2 10.3 %, Con 3 6.2 %, Proposed
5.8 %, ``reporting/paper_reference.json``). A sweep gives a method a front of operating points;
the detection rate it reaches at one of the paper's FP rates is interpolated linearly between
the two front points whose FP rates bracket it. Outside the front's FP range the rate is "not
reached": nothing is extrapolated.

RECON (the paper has no operating curves): the interval given with an interpolated rate is
the same linear interpolation of the two points' interval bounds (``dr_low``, ``dr_high``, the
bootstrap over objects of ``detection_rate``). It carries the uncertainty of the detection
rates at the two points, not that of their FP rates or of the front's shape; it is NaN when
either point has no interval. A bootstrap of the whole front would need the per-unit counts
of every job and is not done.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from omnibench.sweeps.pareto import front

#: ``status`` of a level: on a front point, between two, outside the front's FP range, no front at all.
AT_POINT, INTERPOLATED, NOT_REACHED, NO_FRONT = "at a point", "interpolated", "not reached", "no front"
#: Columns of :func:`rates_at_levels`.
LEVEL_COLUMNS = ("method", "level", "fp_target", "dr", "dr_low", "dr_high", "status", "fp_min", "fp_max",
                 "best_label", "best_dr", "best_fp_rate")


@dataclass(frozen=True)
class RateAt:
    """The detection rate of a front at one FP rate.

    Parameters
    ----------
    dr, dr_low, dr_high : float
        Interpolated rate and interval (NaN when not reached or without an interval).
    status : str
        :data:`AT_POINT`, :data:`INTERPOLATED`, :data:`NOT_REACHED` or :data:`NO_FRONT`.
    fp_min, fp_max : float
        The front's FP range (NaN without a front).
    """

    dr: float
    dr_low: float
    dr_high: float
    status: str
    fp_min: float
    fp_max: float


def rate_at(fp: Sequence[float], dr: Sequence[float], dr_low: Sequence[float], dr_high: Sequence[float],
            target: float) -> RateAt:
    """Interpolate a front linearly in (FP rate, DR) at ``target`` (see the module docstring, RECON interval).

    Parameters
    ----------
    fp, dr, dr_low, dr_high : sequence of float
        The front's points (any order; repeated identical points count once).
    target : float
        The FP rate (a fraction) to read the front at.

    Returns
    -------
    RateAt
        ``not reached`` when ``target`` lies outside ``[min fp, max fp]``; a single point is
        reached only at its own FP rate.
    """
    pts = pd.DataFrame({"fp": fp, "dr": dr, "lo": dr_low, "hi": dr_high}, dtype=float)
    pts = pts.dropna(subset=["fp", "dr"]).sort_values(["fp", "dr"], kind="stable")
    pts = pts.drop_duplicates(subset=["fp"], keep="last")  # a front has one rate per FP rate; keep the highest
    if pts.empty:
        return RateAt(math.nan, math.nan, math.nan, NO_FRONT, math.nan, math.nan)
    x, y, lo, hi = (pts[c].to_numpy(float) for c in ("fp", "dr", "lo", "hi"))
    fp_min, fp_max = float(x[0]), float(x[-1])
    if not fp_min <= target <= fp_max:
        return RateAt(math.nan, math.nan, math.nan, NOT_REACHED, fp_min, fp_max)
    exact = np.flatnonzero(x == target)
    if exact.size:
        i = int(exact[0])
        return RateAt(float(y[i]), float(lo[i]), float(hi[i]), AT_POINT, fp_min, fp_max)
    j = int(np.searchsorted(x, target))  # x[j - 1] < target < x[j]
    w = (target - x[j - 1]) / (x[j] - x[j - 1])

    def between(v: np.ndarray) -> float:
        return float((1 - w) * v[j - 1] + w * v[j])

    return RateAt(between(y), between(lo), between(hi), INTERPOLATED, fp_min, fp_max)


def rates_at_levels(table: pd.DataFrame, levels: Sequence[tuple[str, float]]) -> pd.DataFrame:
    """Every method's detection rate at every FP level, read off its (FP rate, DR) front.

    Parameters
    ----------
    table : DataFrame
        A sweep table (:func:`omnibench.sweeps.table.sweep_table`; columns ``method``, ``label``,
        ``fp_rate``, ``dr``, ``dr_low``, ``dr_high``).
    levels : sequence of (str, float)
        Name and FP rate (a fraction) of each level, e.g. ``("Proposed (Table 1)", 0.058)``.

    Returns
    -------
    DataFrame
        Columns :data:`LEVEL_COLUMNS`, one row per method (table order) and level (given order).
        Besides the interpolated rate, ``best_*`` name the method's best measured point at the
        level: the highest detection rate among its points with an FP rate at most the level (a
        front point; empty when every point lies above it).
    """
    rows = []
    for method in dict.fromkeys(table["method"]):
        f = front(table, method, "fp")
        for name, target in levels:
            r = rate_at(f["fp_rate"], f["dr"], f["dr_low"], f["dr_high"], target)
            within = f[f["fp_rate"] <= target]
            best = within.sort_values("dr", kind="stable").iloc[-1] if not within.empty else None
            rows.append({"method": method, "level": name, "fp_target": target, "dr": r.dr, "dr_low": r.dr_low,
                         "dr_high": r.dr_high, "status": r.status, "fp_min": r.fp_min, "fp_max": r.fp_max,
                         "best_label": None if best is None else str(best["label"]),
                         "best_dr": math.nan if best is None else float(best["dr"]),
                         "best_fp_rate": math.nan if best is None else float(best["fp_rate"])})
    return pd.DataFrame(rows, columns=list(LEVEL_COLUMNS))
