"""The bootstrap's kept draw counts: a cell asked for again (another method, the same seed and units) gives the
numbers and leaves the generator where drawing it again would, to the bit."""

from __future__ import annotations

import numpy as np
import pytest

from omnibench.evaluation import bootstrap
from omnibench.evaluation.bootstrap import cell_rng, clustered_sums, ratio_interval
from tests.evaluation.bootstrap_reference import reference_sums


def _reference_ratio_interval(hits: np.ndarray, totals: np.ndarray, resamples: int, confidence: float,
                              rng: np.random.Generator) -> tuple[float, float]:
    """The units' percentile bootstrap drawn index by index, with NumPy's own quantiles."""
    idx = rng.integers(0, len(hits), size=(resamples, len(hits)))
    num, den = hits[idx].sum(axis=1).astype(float), totals[idx].sum(axis=1).astype(float)
    ratios = np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan)
    alpha = (1.0 - confidence) / 2.0
    return float(np.nanquantile(ratios, alpha)), float(np.nanquantile(ratios, 1.0 - alpha))


@pytest.fixture(autouse=True)
def _empty_memo(monkeypatch):
    monkeypatch.setattr(bootstrap, "_draw_memo", type(bootstrap._draw_memo)())
    monkeypatch.setattr(bootstrap, "_draw_memo_bytes", [0])


def _counts(seed: int, units: int, clips: int) -> tuple[np.ndarray, np.ndarray]:
    gen = np.random.default_rng(seed)
    totals = gen.integers(0, 40, size=units)
    return np.column_stack([gen.binomial(totals, 0.7), totals]), np.sort(gen.integers(0, clips, size=units))


@pytest.mark.parametrize("seed", range(4))
def test_a_cell_asked_again_with_other_counts_equals_its_draws(seed):
    columns, clusters = _counts(seed, 60, 7)
    other = columns[::-1].copy()  # another method: the same units and seed, other counts
    first = clustered_sums(columns, clusters, resamples=500, rng=cell_rng(seed, "cell"))
    assert len(bootstrap._draw_memo) == 1
    rng = cell_rng(seed, "cell")
    again = clustered_sums(other, clusters, resamples=500, rng=rng)
    assert len(bootstrap._draw_memo) == 1  # the kept counts were used
    reference_rng = cell_rng(seed, "cell")
    assert np.array_equal(first, reference_sums(columns, clusters, 500, cell_rng(seed, "cell")))
    assert np.array_equal(again, reference_sums(other, clusters, 500, reference_rng))
    assert rng.bit_generator.state == reference_rng.bit_generator.state
    assert rng.random() == reference_rng.random()


def test_other_cluster_sizes_or_resamples_are_drawn_afresh():
    columns, clusters = _counts(3, 50, 5)
    clustered_sums(columns, clusters, resamples=300, rng=cell_rng(1, "c"))
    shifted = np.sort(np.random.default_rng(9).integers(0, 5, size=50))
    for cl, resamples in ((shifted, 300), (clusters, 301)):
        sums = clustered_sums(columns, cl, resamples=resamples, rng=cell_rng(1, "c"))
        assert np.array_equal(sums, reference_sums(columns, cl, resamples, cell_rng(1, "c")))
    assert len(bootstrap._draw_memo) == 3


@pytest.mark.parametrize("seed", range(4))
def test_ratio_interval_asked_again_equals_the_index_by_index_draws(seed):
    gen = np.random.default_rng(seed)
    totals = gen.integers(1, 30, size=45)
    for hits in (gen.binomial(totals, 0.4), gen.binomial(totals, 0.8)):  # two methods, one cell
        rng = cell_rng(seed, "units")
        reference_rng = cell_rng(seed, "units")
        got = ratio_interval(hits, totals, resamples=400, confidence=0.95, rng=rng)
        want = _reference_ratio_interval(hits, totals, 400, 0.95, reference_rng)
        assert got == want
        assert rng.bit_generator.state == reference_rng.bit_generator.state
    assert len(bootstrap._draw_memo) == 1


def test_the_memo_keeps_at_most_its_bytes(monkeypatch):
    monkeypatch.setattr(bootstrap, "DRAW_MEMO_BYTES", 3 * 200 * 40)  # three cells of 200 x 40 one-byte counts
    columns, clusters = _counts(5, 40, 4)
    for k in range(6):
        clustered_sums(columns, clusters, resamples=200, rng=cell_rng(k, "c"))
    assert len(bootstrap._draw_memo) == 3
    assert bootstrap._draw_memo_bytes[0] == sum(c.nbytes for kept, _ in bootstrap._draw_memo.values() for c in kept)
    assert bootstrap._draw_memo_bytes[0] <= bootstrap.DRAW_MEMO_BYTES
    # the cells left out are drawn again, the same
    sums = clustered_sums(columns, clusters, resamples=200, rng=cell_rng(0, "c"))
    assert np.array_equal(sums, reference_sums(columns, clusters, 200, cell_rng(0, "c")))


def test_a_cell_larger_than_a_cells_bytes_is_not_kept(monkeypatch):
    monkeypatch.setattr(bootstrap, "DRAW_MEMO_CELL_BYTES", 100)
    columns, clusters = _counts(2, 30, 3)
    sums = clustered_sums(columns, clusters, resamples=100, rng=cell_rng(2, "c"))
    assert not bootstrap._draw_memo
    assert np.array_equal(sums, reference_sums(columns, clusters, 100, cell_rng(2, "c")))
