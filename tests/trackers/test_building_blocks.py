"""Assignment, direction rule and seam geometry used by the trackers (``docs/reconstructions.md#search-region``)."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnibench.camera.seam import Box
from omnibench.trackers.assignment import assign
from omnibench.trackers.direction import angles_to_heading, choose_candidate, heading
from omnibench.trackers.geometry import BoxShape, FrameGeometry


def _brute_force(cost):
    """Most pairs first, then the least total cost, over all one-to-one matchings."""
    n_r, n_c = cost.shape
    best = (0, 0.0)
    for k in range(min(n_r, n_c), 0, -1):
        for rows in itertools.combinations(range(n_r), k):
            for cols in itertools.permutations(range(n_c), k):
                total = sum(cost[r, c] for r, c in zip(rows, cols, strict=True))
                if math.isfinite(total) and (k > best[0] or total < best[1]):
                    best = (k, total)
        if best[0]:
            return best
    return best


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 4), st.integers(0, 4), st.data())
def test_assignment_has_most_pairs_then_least_cost(n_r, n_c, data):
    cells = data.draw(st.lists(st.one_of(st.floats(0, 50), st.just(math.inf)), min_size=n_r * n_c, max_size=n_r * n_c))
    cost = np.array(cells, dtype=float).reshape(n_r, n_c)
    pairs = assign(cost)
    assert len({r for r, _ in pairs}) == len(pairs) == len({c for _, c in pairs})
    assert all(math.isfinite(cost[r, c]) for r, c in pairs)
    k, total = _brute_force(cost)
    assert len(pairs) == k
    assert sum(cost[r, c] for r, c in pairs) == pytest.approx(total)


def test_heading_sums_the_window_and_is_undefined_when_slow():
    assert heading([(0.0, 0.0), (2.0, 1.0), (4.0, 1.0), (6.0, 0.0)], v_min=0.5) == (6.0, 0.0)
    assert heading([(0.0, 0.0), (0.4, 0.0), (0.8, 0.0), (1.2, 0.0)], v_min=0.5) is None
    assert heading([(5.0, 5.0)] * 4, v_min=0.0) == (0.0, 0.0)  # v_min = 0: a zero heading still counts


def test_angles_to_heading_known_values():
    dx = np.array([1.0, 0.0, -1.0, 1.0, 0.0])
    dy = np.array([0.0, 1.0, 0.0, -1.0, 0.0])
    got = angles_to_heading(dx, dy, (2.0, 0.0))
    assert got == pytest.approx([0.0, math.pi / 2, math.pi, math.pi / 4, 0.0])


def test_choose_candidate_rules():
    dist = np.array([2.0, 5.0, 9.0])
    deltas = np.radians([80.0, 40.0, 5.0])
    assert choose_candidate("paper_direction", dist, deltas, math.radians(60)) == 2
    assert choose_candidate("direction_veto", dist, deltas, math.radians(60)) == 1
    assert choose_candidate("direction_veto", dist, np.radians([90.0, 100.0, 170.0]), math.radians(60)) is None
    assert choose_candidate("direction_veto", dist, None, math.radians(60)) == 0  # heading undefined: nearest
    assert choose_candidate("paper_direction", dist[:1], deltas[:1], math.radians(60)) == 0  # one candidate
    assert choose_candidate("direction_veto", dist[:0], deltas[:0], 1.0) is None


def test_geometry_wraps_and_unwraps_across_the_seam():
    g = FrameGeometry(1280, 640, periodic=True)
    assert g.dx(5.0, 1275.0) == pytest.approx(10.0)
    assert g.unwrap_near(3.0, 1278.0) == pytest.approx(1283.0)
    assert g.unwrap_near(1279.0, -2.0) == pytest.approx(-1.0)
    assert g.wrap(1283.0) == pytest.approx(3.0) and g.wrap(-1.0) == pytest.approx(1279.0)
    assert g.scale == 1.0 and FrameGeometry(1920, 960, True).scale == 1.5
    flat = FrameGeometry(1280, 720, periodic=False)
    assert flat.dx(5.0, 1275.0) == -1270.0 and flat.wrap(1283.0) == 1283.0
    assert not flat.contains(1290.0, 10.0) and g.contains(1290.0, 10.0) and not g.contains(10.0, 640.0)


def test_box_shape_follows_its_centre_across_the_seam():
    g = FrameGeometry(1280, 640, periodic=True)
    box = Box(1270.0, 100.0, 20.0, 30.0)  # runs across the right edge, centre at x = 1280 = 0
    shape = BoxShape.around(box, (0.0, 115.0), g)
    assert (shape.dx, shape.dy, shape.w, shape.h) == (-10.0, -15.0, 20.0, 30.0)
    assert shape.at((1285.0, 120.0), g) == Box(1275.0, 105.0, 20.0, 30.0)  # centre 5, left edge -5 = 1275
