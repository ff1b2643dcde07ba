"""The bootstrap's faster sums and lazy generators give the numbers of the plain formulas, to the bit."""

from __future__ import annotations

import numpy as np
import pytest

from omnibench.evaluation.bootstrap import cell_rng, clustered_sums, lazy_cell_rng, ratio_interval
from omnibench.evaluation.intervals import rate_interval
from tests.evaluation.bootstrap_reference import reference_sums


@pytest.mark.parametrize("seed", range(6))
def test_clustered_sums_of_counts_equal_the_draw_by_draw_sums(seed):
    gen = np.random.default_rng(seed)
    sizes = gen.integers(1, 40, size=int(gen.integers(1, 9)))
    clusters = np.repeat([f"clip-{k}" for k in range(len(sizes))], sizes)
    totals = gen.integers(0, 60, size=len(clusters))
    columns = np.column_stack([gen.binomial(totals, 0.6), totals, gen.integers(0, 5, size=len(clusters))])
    fast = clustered_sums(columns, clusters, resamples=300, rng=cell_rng(seed, "cell"))
    assert np.array_equal(fast, reference_sums(columns, clusters, 300, cell_rng(seed, "cell")))


def test_clustered_sums_of_fractions_take_the_draw_by_draw_path():
    gen = np.random.default_rng(7)
    clusters = np.repeat(np.arange(5), [3, 8, 2, 6, 4])
    columns = gen.random((len(clusters), 2)) * 10.0  # not whole numbers: summed draw by draw, as before
    fast = clustered_sums(columns, clusters, resamples=200, rng=cell_rng(1, "x"))
    assert np.array_equal(fast, reference_sums(columns, clusters, 200, cell_rng(1, "x")))


def test_a_lazy_generator_draws_what_the_generator_draws():
    gen = np.random.default_rng(11)
    totals = gen.integers(1, 20, size=40)
    hits = gen.binomial(totals, 0.5)
    clips = np.repeat(np.arange(8), 5)
    for c in (None, clips):
        eager = rate_interval(hits, totals, c, resamples=400, confidence=0.95, rng=cell_rng(5, "k"))
        lazy = rate_interval(hits, totals, c, resamples=400, confidence=0.95, rng=lazy_cell_rng(5, "k"))
        assert eager == lazy
        assert np.isfinite(eager.low) and eager.low < eager.high


def test_a_cell_without_a_bootstrap_never_makes_its_generator():
    def refuse() -> np.random.Generator:
        raise AssertionError("the generator was made")

    one_trial = rate_interval(np.array([1, 0, 1, 1, 1, 0]), np.ones(6, dtype=np.int64), resamples=500,
                              confidence=0.95, rng=refuse)  # Clopper-Pearson: nothing is drawn
    assert one_trial.kind == "units" and 0.0 < one_trial.low < one_trial.high < 1.0
    few = rate_interval(np.array([1, 2]), np.array([3, 3]), resamples=500, confidence=0.95, rng=refuse)
    assert few.kind == "none"


def test_ratio_interval_with_a_lazy_generator():
    gen = np.random.default_rng(0)
    hits, totals = gen.integers(0, 5, size=30), np.full(30, 5)
    assert ratio_interval(hits, totals, resamples=300, confidence=0.9, rng=lazy_cell_rng(1, "r")) == \
        ratio_interval(hits, totals, resamples=300, confidence=0.9, rng=cell_rng(1, "r"))
