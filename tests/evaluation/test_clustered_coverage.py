"""The clustered bootstrap covers a rate whose clips differ; the per-unit bootstrap does not (docs/metrics.md, Intervals).

Counts are simulated with a known between-clip variance: each clip's true rate is drawn from
a Beta distribution of mean ``P`` (so the pooled rate of the population of clips is ``P``),
each clip has 20-40 units (objects, or blocks of frames) of 1 + Poisson(9) trials each, and
the hits of a unit are Binomial(trials, clip rate). The spread of the clips' rates
(standard deviation 0.082) is several times the within-clip sampling error of a clip's rate
(about 0.026), as between scenes of one benchmark (per-clip FP rates of one method on two
seeds of a scene: 33.4 % and 26.8 %, with per-clip intervals of about +/- 1.2 points).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from omnibench.evaluation.bootstrap import cell_rng, clustered_ratio_interval, expansion
from omnibench.evaluation.intervals import CLUSTERED, MIN_CLUSTERS, UNITS, rate_interval, unit_interval

P = 0.3
KAPPA = 30.0                # Beta(P * KAPPA, (1 - P) * KAPPA): sd of a clip's rate sqrt(P (1 - P) / (KAPPA + 1))
CLIPS = 10
SIMULATIONS = 1000
RESAMPLES = 400
CONFIDENCE = 0.95


def simulated_run(rng: np.random.Generator, clips: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-unit hits, totals and clip labels of one simulated run of ``clips`` clips."""
    rates = rng.beta(P * KAPPA, (1 - P) * KAPPA, clips)
    hits, totals, labels = [], [], []
    for c, rate in enumerate(rates):
        n = int(rng.integers(20, 41))
        t = 1 + rng.poisson(9, n)
        hits.append(rng.binomial(t, rate))
        totals.append(t)
        labels.append(np.full(n, f"clip{c:02d}"))
    return np.concatenate(hits), np.concatenate(totals), np.concatenate(labels)


def coverage(clips: int, seed: int) -> dict[str, float]:
    """Fraction of :data:`SIMULATIONS` runs whose 95 % interval covers ``P``, per interval."""
    data_rng = np.random.default_rng(seed)
    covered = {"clustered": 0, "plain percentile": 0, "per unit": 0}
    for s in range(SIMULATIONS):
        hits, totals, labels = simulated_run(data_rng, clips)
        ci = rate_interval(hits, totals, labels, resamples=RESAMPLES, confidence=CONFIDENCE,
                           rng=cell_rng(seed, f"sim{s}"))
        assert ci.kind == CLUSTERED and ci.clusters == clips
        plain = clustered_ratio_interval(hits, totals, labels, resamples=RESAMPLES, confidence=CONFIDENCE,
                                         rng=cell_rng(seed, f"sim{s}"), expand=False)
        unit = unit_interval(hits, totals, resamples=RESAMPLES, confidence=CONFIDENCE, rng=cell_rng(seed, f"unit{s}"))
        covered["clustered"] += ci.low <= P <= ci.high
        covered["plain percentile"] += plain[0] <= P <= plain[1]
        covered["per unit"] += unit[0] <= P <= unit[1]
    return {k: v / SIMULATIONS for k, v in covered.items()}


def test_clustered_bootstrap_covers_the_pooled_rate_and_the_unit_bootstrap_does_not():
    cov = coverage(CLIPS, seed=20)
    print(f"95 % coverage over {SIMULATIONS} runs of {CLIPS} clips: " + ", ".join(f"{k} {v:.3f}" for k, v in cov.items()))
    assert abs(cov["clustered"] - CONFIDENCE) <= 0.03, cov
    assert cov["per unit"] < 0.90, cov
    # the small-sample expansion is what brings 10 clips to nominal coverage
    assert cov["plain percentile"] < cov["clustered"], cov


@pytest.mark.slow
def test_clustered_bootstrap_covers_with_the_fewest_clips():
    cov = coverage(MIN_CLUSTERS, seed=21)
    print(f"95 % coverage over {SIMULATIONS} runs of {MIN_CLUSTERS} clips: "
          + ", ".join(f"{k} {v:.3f}" for k, v in cov.items()))
    assert abs(cov["clustered"] - CONFIDENCE) <= 0.03, cov
    assert cov["per unit"] < 0.90, cov


def test_expansion_factor_known_answers():
    # sqrt(C / (C - 1)) * t_(C-1, 0.975) / z_0.975
    assert expansion(5, 0.95) == pytest.approx(math.sqrt(5 / 4) * 2.7764451 / 1.9599640, rel=1e-6)
    assert expansion(10, 0.95) == pytest.approx(math.sqrt(10 / 9) * 2.2621572 / 1.9599640, rel=1e-6)
    assert expansion(1, 0.95) == 1.0
    assert expansion(1000, 0.95) == pytest.approx(1.0, abs=2e-3)


def test_clustered_interval_is_deterministic_and_ignores_the_order_of_clips():
    hits, totals, labels = simulated_run(np.random.default_rng(3), 6)
    a = clustered_ratio_interval(hits, totals, labels, resamples=300, confidence=0.95, rng=cell_rng(0, "x"))
    b = clustered_ratio_interval(hits, totals, labels, resamples=300, confidence=0.95, rng=cell_rng(0, "x"))
    # clips are visited in sorted label order: the same units with their clips in reverse order
    by_clip = np.concatenate([np.flatnonzero(labels == lab) for lab in sorted(set(labels), reverse=True)])
    c = clustered_ratio_interval(hits[by_clip], totals[by_clip], labels[by_clip], resamples=300, confidence=0.95,
                                 rng=cell_rng(0, "x"))
    d = clustered_ratio_interval(hits, totals, labels, resamples=300, confidence=0.95, rng=cell_rng(1, "x"))
    assert a == b == c and a != d
    assert a[0] < hits.sum() / totals.sum() < a[1]
    assert all(math.isnan(v) for v in clustered_ratio_interval(hits, totals, labels, resamples=0, confidence=0.95,
                                                               rng=cell_rng(0, "x")))


def test_clustered_interval_carries_the_clip_to_clip_spread():
    # 6 clips, each internally perfectly consistent (every unit of a clip has the clip's ratio) but
    # the clips' ratios spread from 0.1 to 0.6: the per-unit bootstrap of 600 units sees little spread
    ratios = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    totals = np.full((6, 100), 10)
    hits = (ratios[:, None] * totals).astype(int)
    labels = np.repeat([f"c{k}" for k in range(6)], 100)
    ci = rate_interval(hits.ravel(), totals.ravel(), labels, resamples=1000, confidence=0.95, rng=cell_rng(0, "s"))
    unit = rate_interval(hits.ravel(), totals.ravel(), None, resamples=1000, confidence=0.95, rng=cell_rng(0, "s"))
    assert ci.kind == CLUSTERED and ci.clusters == 6 and ci.units == 600
    assert unit.kind == UNITS and unit.clusters == 1
    # the mean of 6 clip rates with sd 0.187: standard error 0.076, so about +/- 0.15 (t with 5 df)
    assert ci.high - ci.low > 0.25
    assert unit.high - unit.low < 0.05


def test_fewer_clips_than_the_minimum_fall_back_to_the_units_and_say_so():
    hits, totals, labels = simulated_run(np.random.default_rng(5), MIN_CLUSTERS - 1)
    ci = rate_interval(hits, totals, labels, resamples=300, confidence=0.95, rng=cell_rng(0, "f"))
    assert ci.kind == UNITS and ci.clusters == MIN_CLUSTERS - 1
    assert (ci.low, ci.high) == unit_interval(hits, totals, resamples=300, confidence=0.95, rng=cell_rng(0, "f"))
    # clips without units (no detections at all) are not clusters
    empty = np.zeros(10, dtype=np.int64)
    ci2 = rate_interval(np.concatenate([hits, empty]), np.concatenate([totals, empty]),
                        np.concatenate([labels, np.full(10, "empty")]), resamples=300, confidence=0.95,
                        rng=cell_rng(0, "f"))
    assert ci2 == ci
