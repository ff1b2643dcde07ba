"""Paired bootstrap interval of the difference of one rate between two runs on the same clips.

Two runs of one config that differ in a parameter score the same clips and the same units
(objects, or blocks of 1 s of frames: :mod:`omnibench.evaluation.units`), so the difference
of a rate between them is far better determined than either rate alone: a unit that both runs
detect, or both miss, carries no doubt about the difference. :func:`paired_difference`
therefore resamples the units both runs share, with the *same* resample applied to both
runs, and takes the percentile interval of ``rate_b - rate_a`` over the resamples
(docs/metrics.md, Intervals; ``omnibench compare``, docs/sweeps.md). With at least
``MIN_CLUSTERS`` clips it resamples clips first and then the units within each drawn clip,
and widens the arms as :func:`omnibench.evaluation.bootstrap.clustered_ratio_interval` does;
with fewer, it resamples the units alone (no scene-to-scene variance in it). Fewer than
``MIN_UNITS`` shared units give no interval, as for a rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from omnibench.evaluation.bootstrap import clustered_sums, expansion
from omnibench.evaluation.intervals import CLUSTERED, MIN_CLUSTERS, MIN_UNITS, NONE, UNITS, IntervalKind


@dataclass(frozen=True)
class UnitCounts:
    """The per-unit counts behind one rate of one run: ``rate = sum(hits) / sum(totals)``.

    Parameters
    ----------
    clips : ndarray
        Clip id of every unit (the clusters).
    keys : ndarray
        Key of every unit within its clip (object key or block index, as text).
    hits, totals : ndarray
        Counts per unit (``0 <= hits``; ``totals`` may be 0 for a unit the run has no count on).
    """

    clips: np.ndarray
    keys: np.ndarray
    hits: np.ndarray
    totals: np.ndarray

    @classmethod
    def empty(cls) -> UnitCounts:
        """No unit."""
        return cls(np.zeros(0, dtype=str), np.zeros(0, dtype=str), np.zeros(0, np.int64), np.zeros(0, np.int64))


@dataclass(frozen=True, slots=True)
class PairedDifference:
    """``rate_b - rate_a`` of the shared units with its paired interval.

    Parameters
    ----------
    delta : float
        The difference of the pooled rates (NaN when either run has no count on the shared units).
    low, high : float
        Its interval (NaN without one).
    kind : {"clustered", "units", "none"}
        How the interval was made (:data:`omnibench.evaluation.intervals.IntervalKind`).
    units, clusters : int
        Shared units with a count in either run, and their clips.
    """

    delta: float
    low: float
    high: float
    kind: IntervalKind
    units: int
    clusters: int

    @property
    def excludes_zero(self) -> bool:
        """True when the interval lies wholly above or below zero."""
        return math.isfinite(self.low) and math.isfinite(self.high) and (self.low > 0 or self.high < 0)


def aligned(a: UnitCounts, b: UnitCounts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The union of the units of ``a`` and ``b`` by (clip, key): ``(clips, counts_a, counts_b)``.

    ``counts_*`` are ``(units, 2)`` arrays of hits and totals (0 where a run lacks the unit),
    sorted by clip and key; units without a count in either run are left out.
    """
    def table(u: UnitCounts) -> dict[tuple[str, str], tuple[float, float]]:
        out: dict[tuple[str, str], tuple[float, float]] = {}
        for clip, key, h, t in zip(u.clips.tolist(), u.keys.tolist(), u.hits.tolist(), u.totals.tolist(),
                                   strict=True):
            h0, t0 = out.get((str(clip), str(key)), (0.0, 0.0))
            out[(str(clip), str(key))] = (h0 + float(h), t0 + float(t))
        return out

    ta, tb = table(a), table(b)
    keys = sorted(k for k in set(ta) | set(tb) if ta.get(k, (0.0, 0.0))[1] > 0 or tb.get(k, (0.0, 0.0))[1] > 0)
    clips = np.array([k[0] for k in keys], dtype=str)
    ca = np.array([ta.get(k, (0.0, 0.0)) for k in keys], dtype=float).reshape(-1, 2)
    cb = np.array([tb.get(k, (0.0, 0.0)) for k in keys], dtype=float).reshape(-1, 2)
    return clips, ca, cb


def paired_difference(a: UnitCounts, b: UnitCounts, *, resamples: int, confidence: float,
                      rng: np.random.Generator) -> PairedDifference:
    """The paired bootstrap interval of ``rate_b - rate_a`` (module docstring).

    Parameters
    ----------
    a, b : UnitCounts
        The units of the rate in the baseline run and in the other run.
    resamples : int
        Bootstrap resamples; 0 gives no interval.
    confidence : float
        Confidence level, e.g. 0.95.
    rng : Generator
        Random source (:func:`omnibench.evaluation.bootstrap.cell_rng`).

    Returns
    -------
    PairedDifference
        Kind ``clustered`` with at least ``MIN_CLUSTERS`` clips, ``units`` with fewer, ``none``
        below ``MIN_UNITS`` shared units, without resamples, or when a run has no count.
    """
    clips, ca, cb = aligned(a, b)
    n = len(clips)
    k = len(np.unique(clips)) if n else 0
    den_a, den_b = ca[:, 1].sum(), cb[:, 1].sum()
    delta = float(cb[:, 0].sum() / den_b - ca[:, 0].sum() / den_a) if den_a > 0 and den_b > 0 else math.nan
    if resamples <= 0 or n < MIN_UNITS or not math.isfinite(delta):
        return PairedDifference(delta, math.nan, math.nan, NONE, n, k)
    clustered = k >= MIN_CLUSTERS
    groups = clips if clustered else np.zeros(n, dtype=np.int64)
    sums = clustered_sums(np.column_stack([ca, cb]), groups, resamples=resamples, rng=rng)
    with np.errstate(invalid="ignore", divide="ignore"):
        diffs = sums[:, 2] / sums[:, 3] - sums[:, 0] / sums[:, 1]
    diffs = diffs[np.isfinite(diffs)]
    if len(diffs) == 0:
        return PairedDifference(delta, math.nan, math.nan, NONE, n, k)
    alpha = (1.0 - confidence) / 2.0
    low, high = (float(q) for q in np.quantile(diffs, [alpha, 1.0 - alpha]))
    if clustered:
        factor = expansion(k, confidence)
        low, high = delta - factor * (delta - low), delta + factor * (high - delta)
    return PairedDifference(delta, max(-1.0, low), min(1.0, high), CLUSTERED if clustered else UNITS, n, k)
