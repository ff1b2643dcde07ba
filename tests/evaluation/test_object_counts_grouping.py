"""object_counts groups by factorised keys: the same table, row for row and dtype for dtype, as pandas' groupby."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from omnibench.evaluation.detection_rate import OBJECT_COUNT_COLUMNS, UNIT_COLUMNS, assign_bins, object_counts
from omnibench.evaluation.units import unit_keys

EDGES = [0, 5, 10, 20, 30]
CLASSES = ["car", "person", "bicycle"]


def grouped_by_pandas(gt: pd.DataFrame, *, group_rule: bool, prefix: str, block: int | None,
                      first_frame: int) -> pd.DataFrame:
    """The counts as a sorted pandas groupby over the string keys gives them (the reference)."""
    kept = gt[~gt["ignore"] & gt["cls"].isin(CLASSES)]
    detected = kept["group_detected"] if group_rule else kept["det"] >= 0
    keys, kind = unit_keys(kept["frame"].to_numpy(np.int64), kept["object"].to_numpy(), prefix, block, first_frame)
    df = pd.DataFrame({"clip": prefix, "object": keys, "unit": kind, "cls": kept["cls"].astype(str),
                       "bin": assign_bins(kept["distance_m"].to_numpy(float), EDGES),
                       "detected": detected.to_numpy(bool).astype(np.int64)})
    out = df.groupby([*UNIT_COLUMNS, "cls", "bin"], sort=True).agg(instances=("detected", "size"),
                                                                       detected=("detected", "sum")).reset_index()
    return out.astype({"instances": "int64", "detected": "int64"})[list(OBJECT_COUNT_COLUMNS)]


def match_table(n: int, seed: int) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    return pd.DataFrame({
        "frame": rng.integers(0, 400, n), "object": rng.integers(0, 60, n),
        "cls": rng.choice(["car", "person", "bicycle", "motorbike"], n),
        "distance_m": np.where(rng.random(n) < 0.05, np.nan, rng.random(n) * 45),
        "ignore": rng.random(n) < 0.1, "det": np.where(rng.random(n) < 0.6, rng.integers(0, 9, n), -1),
        "group_detected": rng.random(n) < 0.7})


@pytest.mark.parametrize("n", [0, 1, 7, 300, 5000])
@pytest.mark.parametrize("block", [None, 10])
@pytest.mark.parametrize("group_rule", [False, True])
def test_counts_equal_pandas_groupby(n, block, group_rule):
    gt = match_table(n, seed=n + (block or 0))
    ours = object_counts(gt, edges=EDGES, classes=CLASSES, group_rule=group_rule, object_prefix="clipA",
                         block=block, first_frame=3)
    reference = grouped_by_pandas(gt, group_rule=group_rule, prefix="clipA", block=block, first_frame=3)
    pd.testing.assert_frame_equal(ours, reference)


def test_counts_known_answer():
    gt = pd.DataFrame({"frame": [0, 1, 2, 0, 1], "object": [7, 7, 7, 3, 3], "cls": ["car", "car", "car", "person", "person"],
                       "distance_m": [4.0, 6.0, 6.5, 12.0, np.nan], "ignore": [False, False, False, False, True],
                       "det": [1, -1, 2, -1, 0], "group_detected": [True, True, True, False, True]})
    out = object_counts(gt, edges=EDGES, classes=CLASSES, group_rule=False, object_prefix="c")
    assert out[["object", "cls", "bin", "instances", "detected"]].values.tolist() == [
        ["c/3", "person", "10-20", 1, 0], ["c/7", "car", "0-5", 1, 1], ["c/7", "car", "5-10", 2, 1]]


@pytest.mark.parametrize("n", [0, 3, 400])
@pytest.mark.parametrize("only_ignored", [False, True])
def test_one_bin_equals_regrouping_the_binned_counts(n, only_ignored):
    """The states counted over all distances: one bin, as the binned counts summed under that bin name."""
    gt = match_table(n, seed=11 + n)
    if only_ignored:
        gt["ignore"] = True  # rows in the state, none of them counted
    for block in (None, 10):
        ours = object_counts(gt, edges=EDGES, classes=CLASSES, group_rule=False, object_prefix="clipA", block=block,
                             one_bin="-")
        binned = object_counts(gt, edges=EDGES, classes=CLASSES, group_rule=False, object_prefix="clipA", block=block)
        reference = binned.assign(bin="-").groupby([*UNIT_COLUMNS, "cls", "bin"], as_index=False).sum()
        pd.testing.assert_frame_equal(ours, reference)
