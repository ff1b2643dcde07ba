"""Confidence intervals of rates, and when a rate has none (docs/metrics.md, Intervals).

A rate is ``hits / total`` over *units* that are independent of each other within a clip:
objects for a detection rate (the frames of one object are correlated), blocks of 1 s of
consecutive frames for the false-positive rate and for the detection rate of clips without
track ids (the detections of one frame, and of neighbouring frames, are;
:mod:`omnibench.evaluation.units`). Units with ``totals == 0`` carry nothing and are left out.
The units of one clip share its scene, so a run's interval is over *clips* when it has enough
of them (:func:`rate_interval`):

* fewer than :data:`MIN_UNITS` units: no interval (NaN, written as null; kind ``none``); the
  rate is shown with its number of units instead (``100.0 % (n = 1 object)``): a resample of
  one or two units has no spread and would read as certainty;
* at least :data:`MIN_CLUSTERS` clips with units: the two-stage (clustered) bootstrap that
  resamples clips, then the units within each drawn clip, with a small-sample expansion
  (:func:`omnibench.evaluation.bootstrap.clustered_ratio_interval`; kind ``clustered``). This
  applies to one-trial units too (object-level detection): the objects of one scene are not
  independent of each other either, so the exact binomial interval over objects is too narrow
  across scenes;
* otherwise (one clip, as every per-clip evaluation, or a few) the interval within the clips,
  over their units, which leaves out the scene-to-scene variance (kind ``units``;
  :func:`unit_interval`): one hit per unit (the units themselves are the Bernoulli trials,
  e.g. object-level detection): the exact Clopper-Pearson interval, valid for independent
  units; several hits per unit (frame-level rate, FP rate): the percentile bootstrap that
  resamples units (:mod:`omnibench.evaluation.bootstrap`);
* every unit with the same ratio (all hits, none, or e.g. 19 of 20 frames each): neither
  bootstrap has any spread; each unit counts as one trial instead, the Clopper-Pearson
  interval for a rate of 0 or 1 and the Wilson interval with ``n`` = units otherwise (RECON:
  frames of one unit fully correlated, the conservative case). This holds with many clips
  too (kind ``units``): the clips agree exactly, there is no observed scene-to-scene
  variance to carry.

:data:`MIN_UNITS` is 5 (RECON: 5 units give 126 distinct bootstrap resamples, 4 only 35, too
few for 2.5 % tails; at 5 the exact 95 % interval of an all-hit rate is ``[0.478, 1]``).
:data:`MIN_CLUSTERS` is 5 for the same count of distinct resamples of the clips (126 at 5,
35 at 4, 10 at 3), and the small-sample expansion makes 5 clips usable: in the simulation of
``tests/evaluation/test_clustered_coverage.py`` (docs/metrics.md, Intervals) the plain percentile
interval of 5 clips covered the true rate in 86.1 % of runs at 95 %, the expanded one in 96.8 %.
Below it the clip-level spread cannot be estimated at all with 1 clip and hardly with 2-4,
and the within-clip interval is reported, marked ``units``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from statistics import NormalDist
from typing import Literal

import numpy as np

from omnibench.evaluation.bootstrap import RngSource, clustered_ratio_interval, ratio_interval

#: Fewest independent units with which an interval is reported.
MIN_UNITS = 5
#: Fewest clips (with units) with which an interval resamples clips (the clustered bootstrap).
MIN_CLUSTERS = 5

#: How an interval was made: resampling clips and their units (``clustered``), over the units
#: of too few clips to resample them (``units``), or not at all (``none``: too few units, no
#: resamples asked for, or no rate).
IntervalKind = Literal["clustered", "units", "none"]
CLUSTERED: IntervalKind = "clustered"
UNITS: IntervalKind = "units"
NONE: IntervalKind = "none"


@dataclass(frozen=True, slots=True)
class Interval:
    """An interval of a rate and how it was made.

    Parameters
    ----------
    low, high : float
        Bounds (NaN when there is none).
    kind : {"clustered", "units", "none"}
        :data:`IntervalKind`.
    units : int
        Units with ``totals > 0`` behind it.
    clusters : int
        Clips with such units.
    """

    low: float
    high: float
    kind: IntervalKind
    units: int
    clusters: int


def checked_kind(kind: str, low: float, high: float) -> IntervalKind:
    """``kind``, or ``none`` when the bounds are not both finite (a file's kind agrees with its bounds).

    Files written before the kind existed read the default ``units`` (their intervals were
    over units); this gives ``none`` where they have no interval.
    """
    if low is None or high is None or not (math.isfinite(low) and math.isfinite(high)):
        return NONE
    return CLUSTERED if kind == CLUSTERED else UNITS if kind == UNITS else NONE


def clopper_pearson(hits: int, n: int, confidence: float) -> tuple[float, float]:
    """Exact (Clopper-Pearson) binomial interval of ``hits / n``; ``(nan, nan)`` when ``n`` is 0.

    Parameters
    ----------
    hits, n : int
        Successes and independent trials (``0 <= hits <= n``).
    confidence : float
        Confidence level, e.g. 0.95.
    """
    # the beta quantile as scipy.special's inverse regularised incomplete beta function, the value
    # scipy.stats.beta.ppf returns, without importing scipy.stats (about a second)
    from scipy.special import betaincinv

    if n <= 0:
        return math.nan, math.nan
    alpha = 1.0 - confidence
    low = 0.0 if hits == 0 else float(betaincinv(hits, n - hits + 1, alpha / 2.0))
    high = 1.0 if hits == n else float(betaincinv(hits + 1, n - hits, 1.0 - alpha / 2.0))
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
                  rng: RngSource) -> tuple[float, float]:
    """The interval of ``sum(hits) / sum(totals)`` over independent units (module rules).

    Parameters
    ----------
    hits, totals : ndarray
        Per-unit counts (``hits <= totals``); units with ``totals == 0`` carry nothing and are left out.
    resamples : int
        Bootstrap resamples; 0 gives ``(nan, nan)`` (no interval asked for).
    confidence : float
        Confidence level.
    rng : Generator or callable
        Random source of the bootstrap (:func:`omnibench.evaluation.bootstrap.cell_rng`), or its factory
        (:func:`~omnibench.evaluation.bootstrap.lazy_cell_rng`: made only if the interval draws).

    Returns
    -------
    tuple of float
        ``(low, high)``; ``(nan, nan)`` without resamples or with fewer than :data:`MIN_UNITS` units.

    Notes
    -----
    Leaving the empty units out of the resampling, rather than drawing them with nothing to
    count, leaves the interval unchanged to first order: a ratio's bootstrap variance is
    ``sum((h - r t)^2) / sum(t)^2`` either way.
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
    return ratio_interval(h, t, resamples=resamples, confidence=confidence, rng=rng)


def rate_interval(hits: np.ndarray, totals: np.ndarray, clips: np.ndarray | None = None, *, resamples: int,
                  confidence: float, rng: RngSource) -> Interval:
    """The interval of ``sum(hits) / sum(totals)`` over clips of units (module rules), and how it was made.

    Parameters
    ----------
    hits, totals : ndarray
        Per-unit counts (``hits <= totals``); units with ``totals == 0`` carry nothing and are left out.
    clips : ndarray or None
        Clip of every unit (the clusters); None: all units from one clip.
    resamples : int
        Bootstrap resamples; 0 gives no interval.
    confidence : float
        Confidence level.
    rng : Generator or callable
        Random source of the bootstrap (:func:`omnibench.evaluation.bootstrap.cell_rng`), or its factory
        (:func:`~omnibench.evaluation.bootstrap.lazy_cell_rng`: made only if the interval draws).

    Returns
    -------
    Interval
        Kind ``clustered`` with at least :data:`MIN_CLUSTERS` clips (unless every unit has the
        same ratio), ``units`` with fewer, ``none`` without resamples or below :data:`MIN_UNITS` units;
        ``units`` and ``clusters`` count the units with ``totals > 0`` and their clips.
    """
    hits = np.asarray(hits, dtype=np.int64)
    totals = np.asarray(totals, dtype=np.int64)
    keep = totals > 0
    h, t = hits[keep], totals[keep]
    c = np.zeros(len(t), dtype=np.int64) if clips is None else np.asarray(clips)[keep]
    n = len(t)
    k = _distinct(c) if n else 0
    if resamples <= 0 or n < MIN_UNITS:
        return Interval(math.nan, math.nan, NONE, n, k)
    ratios = h / t
    if k >= MIN_CLUSTERS and not (ratios == ratios[0]).all():
        low, high = clustered_ratio_interval(h, t, c, resamples=resamples, confidence=confidence, rng=rng)
        return Interval(low, high, CLUSTERED, n, k)
    low, high = unit_interval(h, t, resamples=resamples, confidence=confidence, rng=rng)
    return Interval(low, high, checked_kind(UNITS, low, high), n, k)


def _distinct(labels: np.ndarray) -> int:
    """How many distinct labels (a count of the codes when they are small non-negative whole numbers)."""
    if labels.dtype.kind in "iu" and int(labels.min()) >= 0 and int(labels.max()) < 4 * len(labels) + 64:
        return int(np.count_nonzero(np.bincount(labels)))
    return len(np.unique(labels))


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
