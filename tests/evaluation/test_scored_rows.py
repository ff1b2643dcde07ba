"""``scored_sorted`` gives the rows and order of filtering then stably sorting, and shares a table already in order."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from omnibench.evaluation.scored_rows import scored_sorted


def _reference(table: pd.DataFrame, frames: tuple[int, int], keys: tuple[str, str]) -> pd.DataFrame:
    kept = table[(table["frame"] >= frames[0]) & (table["frame"] < frames[1])]
    return kept.sort_values(list(keys), kind="stable").reset_index(drop=True)


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("frames", [(0, 50), (5, 30)])
def test_same_rows_and_order_as_filter_then_sort(seed, frames):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(0, 300))
    table = pd.DataFrame({"frame": rng.integers(0, 40, n), "det": rng.integers(0, 5, n), "x": rng.random(n)})
    if seed % 2:
        table = table.sort_values(["frame", "det"], kind="stable").reset_index(drop=True)
    got = scored_sorted(table, frames, ("frame", "det"))
    pd.testing.assert_frame_equal(got, _reference(table, frames, ("frame", "det")))


def test_a_sorted_fully_scored_table_is_not_copied():
    table = pd.DataFrame({"frame": [0, 0, 1, 3], "track_id": [1, 2, 1, 1], "x": [1.0, 2.0, 3.0, 4.0]})
    got = scored_sorted(table, (0, 4), ("frame", "track_id"))
    assert np.shares_memory(got["x"].to_numpy(), table["x"].to_numpy())
    assert got.index.equals(pd.RangeIndex(4))


def test_equal_keys_keep_their_order():
    table = pd.DataFrame({"frame": [2, 1, 1, 2], "det": [0, 0, 0, 0], "x": [1.0, 2.0, 3.0, 4.0]})
    assert scored_sorted(table, (0, 3), ("frame", "det"))["x"].tolist() == [2.0, 3.0, 1.0, 4.0]
