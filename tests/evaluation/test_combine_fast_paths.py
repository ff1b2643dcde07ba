"""The combination's faster paths give the numbers of the plain computations, to the bit.

* the bootstrap's percentile interval equals ``np.nanquantile`` of the same ratios;
* a resample of whole counts summed as packed pairs equals the two float sums (:func:`ratio_interval`);
* the detection-rate cells of a :class:`CountTable` equal cells computed from a sorted pandas
  ``groupby`` of the rows of each cell and :func:`rate_interval` over the clip names, and a motion-style
  split of one table equals the cells of each filtered frame.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from omnibench.evaluation import bootstrap
from omnibench.evaluation import detection_rate as dr
from omnibench.evaluation.bootstrap import cell_rng, ratio_interval
from omnibench.evaluation.intervals import rate_interval


@pytest.mark.parametrize("seed", range(8))
def test_percentile_equals_nanquantile(seed):
    gen = np.random.default_rng(seed)
    n = int(gen.integers(1, 1500))
    ratios = gen.integers(0, 40, n) / gen.integers(1, 41, n)  # ties, as ratios of counts have
    ratios[gen.random(n) < 0.05] = np.nan
    for confidence in (0.95, 0.9, 0.5, 0.99, 0.8):
        expected = np.nanquantile(ratios, [(1 - confidence) / 2, 1 - (1 - confidence) / 2]) \
            if not np.isnan(ratios).all() else [math.nan, math.nan]
        got = bootstrap._percentile(ratios, confidence)
        assert np.array_equal(np.asarray(got), np.asarray(expected, dtype=float), equal_nan=True), confidence


def test_percentile_without_ratios_is_nan():
    assert all(math.isnan(v) for v in bootstrap._percentile(np.full(4, np.nan), 0.95))


def _reference_ratio_interval(hits, totals, resamples, confidence, rng):
    hits, totals = np.asarray(hits, float), np.asarray(totals, float)
    idx = rng.integers(0, len(hits), size=(resamples, len(hits)))
    num, den = hits[idx].sum(axis=1), totals[idx].sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratios = np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan)
    alpha = (1 - confidence) / 2
    return tuple(float(v) for v in np.nanquantile(ratios, [alpha, 1 - alpha]))


@pytest.mark.parametrize("seed", range(6))
def test_packed_ratio_interval_equals_the_float_sums(seed):
    gen = np.random.default_rng(seed)
    n = int(gen.integers(2, 60))
    totals = gen.integers(0, 200, n)
    hits = gen.binomial(totals, 0.7)
    got = ratio_interval(hits, totals, resamples=400, confidence=0.95, rng=cell_rng(seed, "ratio"))
    assert got == _reference_ratio_interval(hits, totals, 400, 0.95, cell_rng(seed, "ratio"))
    assert bootstrap._packed(hits.astype(float), totals.astype(float)) is not None


def test_counts_not_packable_take_the_float_sums():
    halves = np.array([0.5, 1.0, 2.0, 1.5, 3.0])
    assert bootstrap._packed(halves, halves + 1) is None
    assert bootstrap._packed(np.array([1.0, 2.0]), np.array([2.0 ** 31, 3.0])) is None
    got = ratio_interval(halves, halves + 1, resamples=300, confidence=0.9, rng=cell_rng(1, "x"))
    assert got == _reference_ratio_interval(halves, halves + 1, 300, 0.9, cell_rng(1, "x"))


EDGES = (0.0, 10.0, 20.0)
SETTINGS = dict(edges=EDGES, classes=("car", "person", "bus"), object_fraction=0.5, resamples=150, confidence=0.95,
                seed=7)


def _counts(seed: int, rows: int) -> pd.DataFrame:
    gen = np.random.default_rng(seed)
    clips = gen.choice([f"c{k}" for k in range(int(gen.integers(1, 8)))], rows)
    unit = gen.choice(["object", "frames"], rows, p=[0.8, 0.2])
    objects = [f"{c}/{k}" for c, k in zip(clips, gen.integers(0, 12, rows), strict=True)]
    inst = gen.integers(1, 25, rows)
    bins = gen.choice(dr.bin_labels(EDGES), rows)
    return pd.DataFrame({"clip": clips, "object": objects, "unit": unit,
                         "cls": gen.choice(["car", "person", "van"], rows), "bin": bins, "instances": inst,
                         "detected": gen.integers(0, inst + 1), "state": gen.choice(["a", "b", "c"], rows)})


def _reference_cells(counts: pd.DataFrame, *, edges, classes, object_fraction, resamples, confidence, seed):
    """Every cell from its filtered rows, a sorted groupby of the units and rate_interval over clip names."""
    out = {}
    for cls in [*classes, dr.ALL]:
        rows_c = counts if cls == dr.ALL else counts[counts["cls"] == cls]
        cells = {}
        for b in [*dr.bin_labels(edges), dr.ALL]:
            rows = rows_c if b == dr.ALL else rows_c[rows_c["bin"] == b]
            if rows.empty and b != dr.ALL:
                continue
            per = rows.groupby(dr.UNIT_COLUMNS, sort=True)[["instances", "detected"]].sum().reset_index()
            inst, det = per["instances"].to_numpy(np.int64), per["detected"].to_numpy(np.int64)
            clips, is_object = per["clip"].to_numpy(str), (per["unit"] == "object").to_numpy(bool)
            obj_hit = (det[is_object] >= object_fraction * inst[is_object]).astype(np.int64)

            def rate(h, t, c, level, key=f"{cls}|{b}"):
                ci = rate_interval(h, t, c, resamples=resamples, confidence=confidence,
                                   rng=cell_rng(seed, f"{key}|{level}"))
                hs, ts = int(h.sum()), int(t.sum())
                return dr.RateCI(hs / ts if ts else float("nan"), ci.low, ci.high, hs, ts, ci.units,
                                 clusters=ci.clusters, interval=ci.kind)

            cells[b] = dr.DetectionRateCell(
                frame=replace(rate(det, inst, clips, "frame"), frame_blocks=int((~is_object).sum())),
                object=rate(obj_hit, np.ones_like(obj_hit), clips[is_object], "object"))
        out[cls] = cells
    return out


def _same(a, b) -> bool:
    return repr(a) == repr(b)  # NaN-aware: NaN != NaN for ==, but their reprs agree


@pytest.mark.parametrize("seed", range(5))
def test_cells_of_a_count_table_equal_the_groupby_cells(seed, monkeypatch):
    monkeypatch.setattr(dr, "_RECENT", type(dr._RECENT)())
    counts = _counts(seed, rows=int(np.random.default_rng(seed).integers(5, 400)))
    expected = _reference_cells(counts, **SETTINGS)
    assert _same(dr._detection_rates(counts.drop(columns="state"), **SETTINGS), expected)
    shuffled = counts.sample(frac=1.0, random_state=seed).reset_index(drop=True)
    assert _same(dr.detection_rates(shuffled, **SETTINGS), expected)  # the row order does not matter


@pytest.mark.parametrize("seed", range(3))
def test_a_split_table_equals_the_filtered_frames(seed, monkeypatch):
    monkeypatch.setattr(dr, "_RECENT", type(dr._RECENT)())
    counts = _counts(10 + seed, rows=300)
    table = dr.count_table(counts)
    state = counts["state"].to_numpy(dtype=object)
    for name in ("a", "b", "c", "none"):
        sub = counts[counts["state"] == name].drop(columns="state").reset_index(drop=True)
        assert _same(dr.detection_rates(table.subset(state == name), **SETTINGS), _reference_cells(sub, **SETTINGS))


def test_the_table_cache_tells_tables_apart(monkeypatch):
    monkeypatch.setattr(dr, "_RECENT", type(dr._RECENT)())
    counts = _counts(3, rows=200)
    table = dr.count_table(counts)
    other = counts.copy()
    other.loc[0, "cls"] = "bus" if other.loc[0, "cls"] != "bus" else "car"
    first = dr.detection_rates(table, **SETTINGS)
    assert _same(dr.detection_rates(dr.count_table(counts), **SETTINGS), first)
    changed = dr.detection_rates(other, **SETTINGS)
    assert _same(changed, _reference_cells(other, **SETTINGS))
    assert not table.same(dr.count_table(other)) and table.same(dr.count_table(counts))


@pytest.mark.parametrize("key", ["car|0-10|frame", "lighting|event|fp_rate", ""])
def test_cell_generators_draw_as_default_rng_of_the_seed_and_cell_name(key):
    import zlib

    for seed in (0, 7, 2 ** 40 + 3):
        plain = np.random.default_rng([seed & 0xFFFFFFFF, zlib.crc32(key.encode("utf-8"))])
        cached = cell_rng(seed, key)
        assert np.array_equal(cached.integers(0, 1000, 64), plain.integers(0, 1000, 64))
        assert np.array_equal(cell_rng(seed, key).multinomial(8, np.full(8, 0.125), size=4),
                              np.random.default_rng([seed & 0xFFFFFFFF, zlib.crc32(key.encode())]).multinomial(
                                  8, np.full(8, 0.125), size=4))


def test_distinct_clip_codes_count_as_unique_does():
    from omnibench.evaluation.intervals import _distinct

    gen = np.random.default_rng(0)
    for _ in range(20):
        codes = np.sort(gen.integers(0, int(gen.integers(1, 30)), int(gen.integers(1, 50))))
        assert _distinct(codes) == len(np.unique(codes)) == _distinct(codes.astype(str))
    assert _distinct(np.array([0, 10 ** 9])) == 2


def test_sorted_codes_order_as_unique_of_the_strings():
    from omnibench.evaluation.codes import sorted_codes

    gen = np.random.default_rng(4)
    values = gen.choice(["b-s2", "a-s10", "a-s9", "c", "Z", "é"], 200).astype(object)
    codes, names = sorted_codes(values)
    ref_names, ref_codes = np.unique(values.astype(str), return_inverse=True)
    assert names == tuple(ref_names.tolist()) and np.array_equal(codes, ref_codes.reshape(-1))
    codes, names = sorted_codes(pd.Series(values, dtype="string"))  # the string dtype of stored tables
    assert names == tuple(ref_names.tolist()) and np.array_equal(codes, ref_codes.reshape(-1))


@pytest.mark.parametrize("seed", range(4))
def test_lighting_objects_sum_as_a_sorted_groupby(seed):
    from omnibench.evaluation.families.lighting import LightingCounts, _per_object

    gen = np.random.default_rng(seed)
    recorded = []
    for clip in gen.permutation([f"clip{k}" for k in range(int(gen.integers(1, 6)))]):
        n = int(gen.integers(0, 40))
        inst = gen.integers(1, 30, n)
        objects = pd.DataFrame({"event": gen.random(n) < 0.4, "clip": clip,
                                "object": [f"{clip}/{k}" for k in gen.integers(0, 9, n)],
                                "instances": inst, "hits": gen.integers(0, inst + 1)})
        recorded.append((None, LightingCounts(exhaustive=True, event=np.zeros(0, bool), tp=np.zeros(0, np.int64),
                                              fp=np.zeros(0, np.int64), objects=objects)))
    for event in (False, True):
        pooled = pd.concat([c.objects[c.objects["event"] == event] for _, c in recorded], ignore_index=True)
        per = pooled.groupby(["clip", "object"], sort=True)[["hits", "instances"]].sum().reset_index()
        hits, inst, clips = _per_object(recorded, event)
        assert np.array_equal(hits, per["hits"].to_numpy(np.int64))
        assert np.array_equal(inst, per["instances"].to_numpy(np.int64))
        names = np.unique(per["clip"].to_numpy(str)) if len(per) else np.zeros(0, str)
        assert np.array_equal(names[clips], per["clip"].to_numpy(str))
