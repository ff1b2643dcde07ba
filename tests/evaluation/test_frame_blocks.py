"""``FramePairs`` scores frames block by block: every block size gives the same matrices (``matching.py``)."""

from __future__ import annotations

import numpy as np
import pytest

from omnibench.evaluation.matching import BLOCK_PAIRS, FramePairs, MatchRule


def _tables(seed: int):
    rng = np.random.default_rng(seed)
    gf = np.sort(rng.integers(0, 40, 400))
    pf = np.sort(rng.integers(0, 40, 500))
    gb = np.column_stack([rng.uniform(0, 990, 400), rng.uniform(0, 400, 400), rng.uniform(5, 80, (400, 2))])
    pb = np.column_stack([rng.uniform(0, 990, 500), rng.uniform(0, 400, 500), rng.uniform(5, 80, (500, 2))])
    pts = pb[:, :2] + pb[:, 2:] / 2 + rng.normal(0, 2, (500, 2))
    return gf, pf, gb, pb, pts


@pytest.mark.parametrize("rule", [MatchRule("iou"), MatchRule("centre_in_box"), MatchRule("centre_distance")])
@pytest.mark.parametrize("width", [1000.0, None])
def test_every_block_size_gives_the_same_frames(rule, width):
    gf, pf, gb, pb, pts = _tables(5)
    whole = list(FramePairs(gf, pf, gb, pb, pts, rule, width, block_pairs=10**9).frames())
    assert len(whole) == len(np.union1d(gf, pf))
    for block in (1, 37, 500, BLOCK_PAIRS):
        got = list(FramePairs(gf, pf, gb, pb, pts, rule, width, block_pairs=block).frames())
        assert [(f, gs, ps) for f, gs, ps, _ in got] == [(f, gs, ps) for f, gs, ps, _ in whole]
        for (_, _, _, a), (_, _, _, b) in zip(got, whole, strict=True):
            for name in ("valid", "cost", "distance_px", "iou", "inside"):
                x, y = getattr(a, name), getattr(b, name)
                assert (x is None) == (y is None)
                if x is not None:
                    np.testing.assert_array_equal(x, y)
