"""Known answers of the shared back end ([P] Secs. III-B and III-C, ``docs/reconstructions.md#morphology``)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.detectors.backend import BackEnd, contour_length, erode_dilate, structuring_element, trace_contours


def _square_mask(side: int, shape=(20, 20), at=(5, 5)) -> np.ndarray:
    mask = np.zeros(shape, np.uint8)
    mask[at[1]:at[1] + side, at[0]:at[0] + side] = 255
    return mask


@pytest.mark.parametrize(("side", "length"), [(1, 1), (2, 4), (3, 8), (4, 12)])
def test_contour_length_of_filled_squares(side, length):
    (contour,) = trace_contours(_square_mask(side))
    assert contour_length(contour) == length


@pytest.mark.parametrize(("side", "kept"), [(1, False), (2, False), (3, True), (4, True)])
def test_only_3x3_and_larger_survive_t_h_7(side, kept):
    back = BackEnd(morph_iterations=0, min_contour_length=7)
    assert len(back.detections(_square_mask(side), periodic=False)) == int(kept)


def test_thin_line_of_five_pixels_survives():
    mask = np.zeros((20, 20), np.uint8)
    mask[5, 3:8] = 255
    (det,) = BackEnd(morph_iterations=0).detections(mask, periodic=False)
    assert det.contour_length == 8 and det.box == Box(3, 5, 5, 1)


@pytest.mark.parametrize("m", [1, 2, 3])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_erode_dilate_equals_opening(m, seed):
    rng = np.random.default_rng(seed)
    noise = (rng.random((60, 80)) > 0.6).astype(np.uint8) * 255
    mask = cv2.dilate(noise, structuring_element(3))  # blobs of many sizes
    kernel = structuring_element(3)
    opened = cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel, iterations=m)
    assert np.array_equal(erode_dilate(mask, m, kernel), opened)
    assert np.array_equal(BackEnd(morph_iterations=m).morphology(mask), opened)


def test_m_erosions_delete_blobs_narrower_than_2m_plus_1():
    for m in (1, 2):
        kernel = structuring_element(3)
        assert not erode_dilate(_square_mask(2 * m, shape=(30, 30)), m, kernel).any()
        assert erode_dilate(_square_mask(2 * m + 1, shape=(30, 30)), m, kernel).any()


def test_box_centre_bottom_centre_and_area():
    mask = np.zeros((40, 60), np.uint8)
    mask[10:20, 30:46] = 255          # 16 x 10 rectangle
    mask[12:15, 33:36] = 0            # with a 3 x 3 hole
    (det,) = BackEnd(morph_iterations=0).detections(mask, periodic=False)
    assert det.box == Box(30, 10, 16, 10)
    assert det.centre == (38.0, 15.0) and det.bottom_centre == (38.0, 20.0)
    assert det.area == 16 * 10 - 9
    assert det.contour_length == 2 * 16 + 2 * 10 - 4


def test_area_counts_only_the_blob_not_its_neighbours_in_the_box():
    mask = np.zeros((40, 60), np.uint8)
    cv2.line(mask, (5, 5), (35, 35), 255, 3)       # diagonal blob: its box holds other pixels
    mask[28:32, 5:9] = 255                         # a separate blob inside that box
    dets = BackEnd(morph_iterations=0).detections(mask, periodic=False)
    assert len(dets) == 2
    assert sum(d.area for d in dets) == cv2.countNonZero(mask)


def test_blob_split_by_seam_is_one_detection():
    width = 100
    mask = np.zeros((50, width), np.uint8)
    mask[20:30, 96:] = 255      # 4 columns at the right edge
    mask[20:30, :6] = 255       # 6 columns at the left edge
    (det,) = BackEnd(morph_iterations=0).detections(mask, periodic=True)
    assert det.box == Box(96, 20, 10, 10)
    assert det.centre == (1.0, 25.0) and det.bottom_centre == (1.0, 30.0)
    assert det.area == 100
    assert det.contour_length == 2 * 10 + 2 * 10 - 4   # traced on the joined blob
    assert len(BackEnd(morph_iterations=0).detections(mask, periodic=False)) == 2


def test_seam_halves_below_threshold_are_kept_once_joined():
    mask = np.zeros((20, 50), np.uint8)
    mask[5:7, 49] = 255          # 1 x 2 piece: C_p 2
    mask[5:7, 0:2] = 255         # 2 x 2 piece: C_p 4 -> joined 3 x 2 blob, C_p 6
    assert BackEnd(morph_iterations=0, min_contour_length=5).detections(mask, periodic=True)[0].contour_length == 6
    assert BackEnd(morph_iterations=0, min_contour_length=5).detections(mask, periodic=False) == ()


def test_diagonal_touch_across_seam_joins_but_distant_rows_do_not():
    mask = np.zeros((40, 50), np.uint8)
    mask[10:14, 46:] = 255
    mask[14:18, :4] = 255        # touches the right piece diagonally (row 13 -> row 14)
    mask[30:34, 46:] = 255
    mask[20:24, :4] = 255        # same edges, rows far apart: separate
    dets = BackEnd(morph_iterations=0).detections(mask, periodic=True)
    assert [d.box for d in dets] == [Box(46, 10, 8, 8), Box(0, 20, 4, 4), Box(46, 30, 4, 4)]


def test_band_around_the_whole_image_is_one_detection():
    mask = np.zeros((30, 40), np.uint8)
    mask[10:13, :] = 255
    (det,) = BackEnd(morph_iterations=0).detections(mask, periodic=True)
    assert det.box == Box(0, 10, 40, 3) and det.area == 120


def test_detections_are_sorted_and_deterministic():
    rng = np.random.default_rng(3)
    mask = cv2.dilate(((rng.random((80, 120)) > 0.97) * 255).astype(np.uint8), structuring_element(5))
    back = BackEnd()
    first = back.detections(back.morphology(mask), periodic=True)
    assert first == back.detections(back.morphology(mask.copy()), periodic=True)
    keys = [(d.box.y, d.box.x) for d in first]
    assert keys == sorted(keys) and len(first) > 3
