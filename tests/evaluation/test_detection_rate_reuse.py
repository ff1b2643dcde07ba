"""The detection-rate cells are computed once per distinct input, and their unit order is that of a sorted groupby.

``_unit_codes`` factorises the units column by column; its codes, clips and kinds equal those of a
sorted factorisation of the ``(clip, object, unit)`` tuples (the order the bootstrap resamples in).
``detection_rates`` of counts it has seen gives the same cells without bootstrapping again, and
bootstraps again when a count or a setting differs.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from omnibench.evaluation import detection_rate as dr

EDGES = (0.0, 10.0, 20.0)
SETTINGS = dict(edges=EDGES, classes=("car", "person"), object_fraction=0.5, resamples=200, confidence=0.95, seed=3)


def _counts(seed: int = 0, rows: int = 300) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    clips = rng.choice(["b-s2", "a-s10", "a-s9", "c"], rows)
    objects = [f"{c}/{k}" for c, k in zip(clips, rng.integers(0, 30, rows), strict=True)]
    inst = rng.integers(1, 20, rows)
    return pd.DataFrame({"clip": clips, "object": objects, "unit": rng.choice(["object", "frames"], rows),
                         "cls": rng.choice(["car", "person"], rows), "bin": rng.choice(["0-10", "10-20"], rows),
                         "instances": inst, "detected": rng.integers(0, inst + 1)})


def test_unit_codes_are_the_sorted_factorisation_of_the_unit_tuples():
    counts = _counts()
    codes, clips, kinds = dr._unit_codes(counts)
    keys = pd.MultiIndex.from_arrays([counts[c].to_numpy(dtype=object) for c in dr.UNIT_COLUMNS])
    ref_codes, ref_uniques = pd.factorize(keys, sort=True)
    assert np.array_equal(codes, ref_codes)
    assert list(clips) == list(ref_uniques.get_level_values(0))
    assert list(kinds) == list(ref_uniques.get_level_values(2))
    assert clips.dtype.kind == "U" and kinds.dtype == object
    empty = dr._unit_codes(counts.iloc[0:0])
    assert [len(a) for a in empty] == [0, 0, 0]


def test_the_same_counts_are_bootstrapped_once(monkeypatch):
    calls = []
    compute = dr._detection_rates

    def counting(*args, **kwargs):
        calls.append(1)
        return compute(*args, **kwargs)

    monkeypatch.setattr(dr, "_detection_rates", counting)
    monkeypatch.setattr(dr, "_RECENT", type(dr._RECENT)())
    first = dr.detection_rates(_counts(), **SETTINGS)
    again = dr.detection_rates(_counts(), **SETTINGS)  # equal counts, another frame
    assert len(calls) == 1
    assert again == first and again is not first and again["car"] is not first["car"]
    changed = _counts()
    changed.loc[0, "detected"] = (changed.loc[0, "detected"] + 1) % (changed.loc[0, "instances"] + 1)
    dr.detection_rates(changed, **SETTINGS)
    dr.detection_rates(_counts(), **{**SETTINGS, "seed": 4})
    assert len(calls) == 3


def test_reused_cells_equal_cells_computed_afresh(monkeypatch):
    counts = _counts(seed=5)
    monkeypatch.setattr(dr, "_RECENT", type(dr._RECENT)())
    dr.detection_rates(counts, **SETTINGS)
    reused = dr.detection_rates(counts, **SETTINGS)
    assert reused == dr._detection_rates(counts, **SETTINGS)
