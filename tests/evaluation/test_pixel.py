"""CDnet pixel confusion and metrics against hand computation (``docs/internals.md``, ``docs/metrics.md``)."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from omnibench.errors import OmnibenchError
from omnibench.evaluation.pixel import PixelConfusion, average_metrics, cdnet_metrics

LABELS = np.array([[255, 255, 0, 0],
                   [50, 50, 170, 85],
                   [0, 0, 255, 0],
                   [0, 0, 0, 0]], dtype=np.uint8)
MASK = np.array([[255, 0, 255, 0],
                 [255, 0, 255, 255],
                 [0, 0, 255, 127],
                 [0, 0, 0, 0]], dtype=np.uint8)
ROI = np.full((4, 4), 255, np.uint8)
ROI[3, 3] = 0


def test_hand_made_confusion_with_50_85_170_labels():
    conf = PixelConfusion()
    conf.add(MASK, LABELS, ROI)
    # TP (0,0),(2,2); FN (0,1); FP (0,2) and the detected shadow (1,0); 170, 85 and the off-ROI pixel not counted;
    # the 127 value at (2,3) is background.
    assert (conf.tp, conf.fp, conf.fn, conf.tn) == (2, 2, 1, 8)
    assert (conf.shadow_errors, conf.shadow_pixels, conf.frames) == (1, 2, 1)
    m = conf.metrics()
    assert m.recall == pytest.approx(2 / 3)
    assert m.specificity == pytest.approx(8 / 10)
    assert m.fpr == pytest.approx(2 / 10)
    assert m.fnr == pytest.approx(1 / 3)
    assert m.pwc == pytest.approx(100 * 3 / 13)
    assert m.precision == pytest.approx(0.5)
    assert m.f_measure == pytest.approx(4 / 7)
    assert conf.fpr_shadow == pytest.approx(0.5)


def test_bool_mask_equals_uint8_mask_and_counts_sum_over_frames():
    a, b = PixelConfusion(), PixelConfusion()
    a.add(MASK, LABELS, ROI)
    a.add(MASK, LABELS, ROI)
    b.add(MASK == 255, LABELS, ROI)
    assert (a.tp, a.fp, a.fn, a.tn, a.frames) == (4, 4, 2, 16, 2)
    assert (b + b).to_dict() == a.to_dict()
    assert PixelConfusion.from_dict(a.to_dict()) == a


def test_labels_at_another_resolution_are_resized_nearest():
    big_labels = np.kron(LABELS, np.ones((3, 3), np.uint8))
    big_roi = np.kron(ROI, np.ones((3, 3), np.uint8))
    small = PixelConfusion()
    small.add(MASK, big_labels, big_roi)
    ref = PixelConfusion()
    ref.add(MASK, LABELS, ROI)
    assert small.to_dict() == ref.to_dict()
    big = PixelConfusion()
    big.add(np.kron(MASK, np.ones((2, 2), np.uint8)), LABELS, ROI)
    assert (big.tp, big.fp, big.fn, big.tn) == (8, 8, 4, 32)


def test_three_channel_labels_read_from_first_channel():
    conf = PixelConfusion()
    conf.add(MASK, np.dstack([LABELS] * 3), ROI)
    assert (conf.tp, conf.fp, conf.fn, conf.tn) == (2, 2, 1, 8)


def test_zero_denominators_are_nan_and_bad_shapes_raise():
    m = cdnet_metrics(0, 0, 0, 5)
    assert math.isnan(m.recall) and math.isnan(m.precision) and math.isnan(m.f_measure)
    assert m.specificity == 1.0 and m.pwc == 0.0
    with pytest.raises(OmnibenchError, match="frame 3"):
        PixelConfusion().add(np.zeros((2, 2, 3), np.uint8), LABELS, where="clip frame 3")


def test_average_is_per_category_then_over_categories():
    a = cdnet_metrics(1, 0, 1, 8)   # recall 0.5
    b = cdnet_metrics(1, 0, 0, 9)   # recall 1.0
    c = cdnet_metrics(0, 0, 1, 9)   # recall 0.0
    assert average_metrics([a, b, c]).recall == pytest.approx(0.5)
    assert average_metrics([a, b, c], ["x", "x", "y"]).recall == pytest.approx((0.75 + 0.0) / 2)


@pytest.mark.data
def test_cdnet_highway_ground_truth_as_mask_is_perfect(data_root):
    clip = data_root / "cdnet_highway"
    roi = cv2.imread(str(clip / "ROI.bmp"), cv2.IMREAD_GRAYSCALE)
    conf = PixelConfusion()
    for i in (800, 1000, 1200):
        labels = cv2.imread(str(clip / "groundtruth" / f"gt{i:06d}.png"), cv2.IMREAD_UNCHANGED)
        conf.add(np.where(labels[..., 0] == 255, 255, 0).astype(np.uint8), labels, roi)
    m = conf.metrics()
    assert conf.tp > 0 and conf.fp == 0 and conf.fn == 0
    assert m.recall == 1.0 and m.precision == 1.0 and m.pwc == 0.0
