"""Confidence intervals of rates, and when a rate has none (spec ``algorithms.md`` §7.1; issue 22).

A rate is ``hits / total`` over *units* that are independent of each other: objects for a
detection rate (the frames of one object are correlated), frames for the false-positive
rate (the detections of one frame are). The interval follows three rules:

* fewer than :data:`MIN_UNITS` units: no interval (NaN, written as null); the rate is shown
  with its number of units instead (``100.0 % (n = 1 object)``): a resample of one or two
  units has no spread and would read as certainty;
* one hit per unit (the units themselves are the Bernoulli trials, e.g. object-level
  detection): the exact Clopper-Pearson interval, valid for independent units;
* several hits per unit (frame-level rate, FP rate): the percentile bootstrap that resamples
  units (:mod:`omnibench.evaluation.bootstrap`); when every unit has the same ratio (all hits,
  none, or e.g. 19 of 20 frames each: the bootstrap has no spread) each unit counts as one
  trial instead, the Clopper-Pearson interval for a rate of 0 or 1 and the Wilson interval
  with ``n`` = units otherwise (RECON: frames of one unit fully correlated, the conservative case).

:data:`MIN_UNITS` is 5 (RECON: 5 units give 126 distinct bootstrap resamples, 4 only 35, too
few for 2.5 % tails; at 5 the exact 95 % interval of an all-hit rate is ``[0.478, 1]``).
"""

from __future__ import annotations

import math
from statistics import NormalDist

import numpy as np

from omnibench.evaluation.bootstrap import ratio_interval

#: Fewest independent units with which an interval is reported.
MIN_UNITS = 5


def clopper_pearson(hits: int, n: int, confidence: float) -> tuple[float, float]:
    """Exact (Clopper-Pearson) binomial interval of ``hits / n``; ``(nan, nan)`` when ``n`` is 0.

    Parameters
    ----------
    hits, n : int
        Successes and independent trials (``0 <= hits <= n``).
    confidence : float
        Confidence level, e.g. 0.95.
    """
    from scipy.stats import beta  # scipy.stats costs a second to import; only intervals need it

    if n <= 0:
        return math.nan, math.nan
    alpha = 1.0 - confidence
    low = 0.0 if hits == 0 else float(beta.ppf(alpha / 2.0, hits, n - hits + 1))
    high = 1.0 if hits == n else float(beta.ppf(1.0 - alpha / 2.0, hits + 1, n - hits))
    return low, high


def wilson_interval(hits: float, total: float, confidence: float) -> tuple[float, float]:
    """Wilson score interval of ``hits / total`` (NaN, NaN when ``total`` is 0)."""
    if total <= 0:
        return math.nan, math.nan
    z = NormalDist().inv_cdf(0.5 + confidence / 2)
    p = hits / total
    denom = 1 + z * z / total
    centre = (p + z * z / (2 * total)) / denom
    half = z * math.sqrt(p * (1 - p) / total + z * z / (4 * total * total)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def unit_interval(hits: np.ndarray, totals: np.ndarray, *, resamples: int, confidence: float,
                  rng: np.random.Generator) -> tuple[float, float]:
    """The interval of ``sum(hits) / sum(totals)`` over independent units (module rules).

    Parameters
    ----------
    hits, totals : ndarray
        Per-unit counts (``hits <= totals``); units with ``totals == 0`` carry nothing and are not counted.
    resamples : int
        Bootstrap resamples; 0 gives ``(nan, nan)`` (no interval asked for).
    confidence : float
        Confidence level.
    rng : Generator
        Random source of the bootstrap (:func:`omnibench.evaluation.bootstrap.cell_rng`).

    Returns
    -------
    tuple of float
        ``(low, high)``; ``(nan, nan)`` without resamples or with fewer than :data:`MIN_UNITS` units.
    """
    hits = np.asarray(hits, dtype=np.int64)
    totals = np.asarray(totals, dtype=np.int64)
    keep = totals > 0
    h, t = hits[keep], totals[keep]
    n = len(t)
    if resamples <= 0 or n < MIN_UNITS:
        return math.nan, math.nan
    if (t == 1).all():
        return clopper_pearson(int(h.sum()), n, confidence)
    ratios = h / t
    if (ratios == ratios[0]).all():
        if ratios[0] in (0.0, 1.0):
            return clopper_pearson(int(ratios[0]) * n, n, confidence)
        return wilson_interval(float(ratios[0]) * n, n, confidence)
    return ratio_interval(hits, totals, resamples=resamples, confidence=confidence, rng=rng)


def units_of(totals: np.ndarray) -> int:
    """Number of units that carry something (``totals > 0``)."""
    return int((np.asarray(totals) > 0).sum())


def rate_text(rate: float, low: float, high: float, units: int, unit: str, *, missing: str = "-") -> str:
    """A rate in percent with its interval, or with its number of units when it has none.

    ``85.0 % [78.0 %, 91.0 %]``; ``100.0 % (n = 1 object)`` without an interval;
    ``missing`` when the rate itself is undefined.
    """
    if rate is None or not math.isfinite(rate):
        return missing
    text = f"{100.0 * rate:.1f} %"
    if low is not None and high is not None and math.isfinite(low) and math.isfinite(high):
        return f"{text} [{100.0 * low:.1f} %, {100.0 * high:.1f} %]"
    return f"{text} (n = {units} {unit}{'' if units == 1 else 's'})"
