"""Rotated boxes: corners, inside test, AABB and IoU by polygon clipping, against known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from omnibench.camera.rotated import aabb_size, clip_convex, corners, inside, polygon_area, rotated_iou


def test_corners_turn_clockwise_on_the_image():
    c = corners(0, 0, 4, 2, 90)  # centre (2, 1); turned a quarter clockwise (y down): 2 wide, 4 high
    assert np.allclose(c, [[3, -1], [3, 3], [1, 3], [1, -1]])
    assert np.allclose(corners(1, 2, 4, 2, 0), [[1, 2], [5, 2], [5, 4], [1, 4]])


def test_iou_known_answers():
    assert rotated_iou((0, 0, 2, 2, 30), (0, 0, 2, 2, 30)) == pytest.approx(1.0)
    # unit square and the same square turned 45 degrees: a regular octagon of area 2 (sqrt 2 - 1)
    octagon = 2 * (math.sqrt(2) - 1)
    assert rotated_iou((0, 0, 1, 1, 45), (0, 0, 1, 1, 0)) == pytest.approx(octagon / (2 - octagon))
    # 4x2 and its quarter turn about the same centre: a 2x2 overlap
    assert rotated_iou((0, 0, 4, 2, 90), (0, 0, 4, 2, 0)) == pytest.approx(4 / (8 + 8 - 4))
    assert rotated_iou((0, 0, 4, 2, 180), (0, 0, 4, 2, 0)) == pytest.approx(1.0)
    # axis-aligned boxes half overlapping: the plain formula
    assert rotated_iou((0, 0, 2, 2, 0), (1, 0, 2, 2, 0)) == pytest.approx(2 / 6)
    assert rotated_iou((0, 0, 2, 2, 10), (50, 50, 2, 2, 0)) == 0.0
    assert rotated_iou((0, 0, 0, 2, 10), (0, 0, 2, 2, 0)) == 0.0
    assert rotated_iou((0, 0, 2, 2, float("nan")), (0, 0, 2, 2, 0)) == 0.0


def test_clipping_agrees_with_a_pixel_count():
    rng = np.random.default_rng(3)
    ys, xs = np.mgrid[0:200, 0:200] + 0.5
    for _ in range(5):
        a = (*rng.uniform(40, 80, 2), *rng.uniform(30, 80, 2), rng.uniform(-90, 90))
        b = (*rng.uniform(40, 80, 2), *rng.uniform(30, 80, 2), 0.0)
        masks = []
        for x, y, w, h, t in (a, b):
            masks.append(inside(xs - (x + w / 2), ys - (y + h / 2), w, h, t))
        counted = (masks[0] & masks[1]).sum()
        assert polygon_area(clip_convex(corners(*a), corners(*b))) == pytest.approx(counted, rel=0.02, abs=30)


def test_inside_and_aabb_of_a_turned_box():
    # a 10x2 box turned 90 degrees is 2 wide and 10 high
    assert inside(np.array([0.0, 0.0, 3.0]), np.array([4.5, -4.5, 0.0]), 10, 2, 90).tolist() == [True, True, False]
    w, h = aabb_size(np.array([10.0]), np.array([2.0]), np.array([90.0]))
    assert (w[0], h[0]) == (pytest.approx(2.0), pytest.approx(10.0))
    w, h = aabb_size(np.array([1.0]), np.array([1.0]), np.array([45.0]))
    assert w[0] == pytest.approx(math.sqrt(2))
