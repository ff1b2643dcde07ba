"""The periodic ERP seam and its box helpers (``docs/reconstructions.md#erp-seam``)."""

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from omnibench.camera.seam import (
    Box,
    align_to,
    centre_distance,
    centre_distance_matrix,
    centre_in_box,
    iou,
    iou_matrix,
    union_box,
    wrap_x,
    wrapped_dx,
    wrapped_dx_array,
)

W = 1280.0
coords = st.floats(-3 * W, 3 * W, allow_nan=False, allow_infinity=False)


@st.composite
def boxes(draw, max_w=W / 3):
    return Box(
        draw(st.floats(0.0, W, exclude_max=True)),
        draw(st.floats(0.0, 600.0)),
        draw(st.floats(1.0, max_w)),
        draw(st.floats(1.0, 200.0)),
    )


@given(coords, coords)
def test_wrapped_distance_is_symmetric_and_at_most_half_the_width(a, b):
    ab, ba = wrapped_dx(a, b, W), wrapped_dx(b, a, W)
    assert abs(ab) <= W / 2 and abs(ba) <= W / 2
    assert abs(ab) == pytest.approx(abs(ba), abs=1e-6)
    # it is a difference modulo W
    assert math.remainder(ab - (a - b), W) == pytest.approx(0.0, abs=1e-6)
    assert wrapped_dx_array(np.array([a]), b, W)[0] == pytest.approx(ab, abs=1e-6)


@given(coords)
def test_wrap_x_range(x):
    w = wrap_x(x, W)
    assert 0.0 <= w < W
    assert math.remainder(w - x, W) == pytest.approx(0.0, abs=1e-6)


@given(boxes(), boxes())
def test_iou_is_invariant_under_half_turn_shift(box, reference):
    """A box across the seam and the same box shifted by -W/2 give the same IoU vs the shifted reference."""
    shifted = box.shifted(-W / 2).normalised(W)
    shifted_ref = reference.shifted(-W / 2).normalised(W)
    assert iou(box, reference, W) == pytest.approx(iou(shifted, shifted_ref, W), abs=1e-9)
    assert iou(box, reference, W) == pytest.approx(iou(reference, box, W), abs=1e-9)


def test_split_box_example():
    across = Box(1250.0, 100.0, 60.0, 40.0)  # runs from 1250 to 1310 = 30 px past the seam
    assert across.crosses_seam(W)
    reference = Box(5.0, 110.0, 40.0, 40.0)  # left edge part, 5..45
    moved = across.shifted(-W / 2).normalised(W)
    assert not moved.crosses_seam(W)
    expected = (25.0 * 30.0) / (60 * 40 + 40 * 40 - 25 * 30)
    assert iou(across, reference, W) == pytest.approx(expected)
    assert iou(moved, reference.shifted(-W / 2).normalised(W), W) == pytest.approx(expected)
    assert iou(across, reference, None) == 0.0  # without the period they do not touch


@given(st.lists(boxes(), min_size=1, max_size=4), st.lists(boxes(), min_size=1, max_size=4))
def test_matrices_agree_with_pairwise_helpers(gt, pred):
    ious = iou_matrix(gt, pred, W)
    dists = centre_distance_matrix(gt, pred, W)
    for i, g in enumerate(gt):
        for j, p in enumerate(pred):
            assert ious[i, j] == pytest.approx(iou(g, p, W), abs=1e-9)
            assert dists[i, j] == pytest.approx(centre_distance(g, p, W), abs=1e-6)
    assert np.all((ious >= 0) & (ious <= 1 + 1e-12)) and np.all(dists >= 0)


def test_empty_matrices():
    assert iou_matrix([], [Box(0, 0, 1, 1)], W).shape == (0, 1)
    assert centre_distance_matrix([Box(0, 0, 1, 1)], [], None).shape == (1, 0)


@given(boxes(), st.integers(-3, 3))
def test_align_to_picks_the_nearest_copy(box, turns):
    reference = Box(wrap_x(box.x + 17.0, W), box.y, box.w, box.h)
    aligned = align_to(box.shifted(turns * W), reference, W)
    assert abs(aligned.centre[0] - reference.centre[0]) <= W / 2 + 1e-6
    assert math.remainder(aligned.x - box.x, W) == pytest.approx(0.0, abs=1e-6)


@given(st.floats(1.0, 80.0), st.floats(1.0, 80.0), st.floats(0.0, 300.0))
def test_union_merges_the_two_halves_of_a_split_blob(left_w, right_w, y):
    right_half = Box(W - right_w, y, right_w, 30.0)  # touches x = W - 1
    left_half = Box(0.0, y + 5.0, left_w, 20.0)  # touches x = 0
    for order in ([right_half, left_half], [left_half, right_half]):
        merged = union_box(order, W)
        assert merged.x == pytest.approx(W - right_w, abs=1e-6)
        assert merged.w == pytest.approx(left_w + right_w, abs=1e-6)
        assert merged.y == y and merged.h == pytest.approx(30.0)
        assert merged.crosses_seam(W)


@given(boxes(), st.floats(-0.5, 0.5), st.floats(0.0, 1.0))
def test_centre_in_box_across_the_seam(box, fx, fy):
    point = (wrap_x(box.centre[0] + fx * box.w * 0.999, W), box.y + fy * box.h)
    assert centre_in_box(point, box, W)
    far = (wrap_x(box.centre[0] + box.w / 2 + 1.0, W), point[1])
    assume(box.w + 2.0 < W)
    assert not centre_in_box(far, box, W)


def test_box_properties():
    box = Box(10.0, 20.0, 30.0, 40.0)
    assert box.centre == (25.0, 40.0) and box.bottom_centre == (25.0, 60.0) and box.area == 1200.0
    assert box.scaled(2.0, 0.5).as_tuple() == (20.0, 10.0, 60.0, 20.0)
    assert Box(-5.0, 0, 1, 1).normalised(W).x == W - 5.0
    assert Box(-5.0, 0, 1, 1).normalised(None).x == -5.0
    with pytest.raises(ValueError):
        union_box([], W)
