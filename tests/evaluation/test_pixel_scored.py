"""The pass's prepared label pixels score every mask as the plain CDnet rules do (``docs/metrics.md``, pixel)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from omnibench.clips.labels import LABEL_CODES, has_invalid_code
from omnibench.errors import OmnibenchError
from omnibench.evaluation.pixel import PixelConfusion, ScoredLabels, frame_confusion, mask_size


def reference_row(frame: int, mask: np.ndarray, labels: np.ndarray, roi: np.ndarray | None) -> tuple[int, ...]:
    """The CDnet confusion of one frame written out pixel rule by pixel rule (``docs/metrics.md``)."""
    h, w = mask.shape
    lab = cv2.resize(labels, (w, h), interpolation=cv2.INTER_NEAREST) if labels.shape != mask.shape else labels
    fg = mask if mask.dtype == bool else mask == 255
    counted = (lab != 170) & (lab != 85)
    if roi is not None:
        r = cv2.resize(roi, (w, h), interpolation=cv2.INTER_NEAREST) if roi.shape != mask.shape else roi
        counted &= r != 0
    pos, neg, shadow = counted & (lab == 255), counted & (lab != 255), counted & (lab == 50)
    return (frame, int((fg & pos).sum()), int((fg & neg).sum()), int((~fg & pos).sum()), int((~fg & neg).sum()),
            int((fg & shadow).sum()), int(shadow.sum()))


def _case(seed: int, size: tuple[int, int], label_size: tuple[int, int], boolean: bool, with_roi: bool):
    rng = np.random.default_rng(seed)
    w, h = size
    labels = rng.choice(np.array(LABEL_CODES, np.uint8), (label_size[1], label_size[0]))
    mask = rng.choice(np.array([0, 127, 255], np.uint8), (h, w))
    if boolean:
        mask = rng.random((h, w)) < 0.3
    roi = (rng.random((label_size[1], label_size[0])) < 0.8).astype(np.uint8) * 255 if with_roi else None
    return mask, labels, roi


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("boolean", [False, True])
@pytest.mark.parametrize("with_roi", [False, True])
@pytest.mark.parametrize("label_size", [(64, 32), (128, 64), (37, 23)])
def test_scored_labels_give_the_rule_by_rule_confusion(seed, boolean, with_roi, label_size):
    mask, labels, roi = _case(seed, (64, 32), label_size, boolean, with_roi)
    scored = ScoredLabels.of(labels, roi, mask_size(mask, "x"), "x")
    expected = reference_row(7, mask, labels, roi)
    assert scored.confusion(7, mask, "x") == expected
    assert frame_confusion(7, mask, labels, roi, "x") == expected
    conf = PixelConfusion()
    conf.add(mask, labels, roi)
    conf.add(mask, labels, roi)
    assert (conf.tp, conf.fp, conf.fn, conf.tn, conf.shadow_errors, conf.shadow_pixels) == \
        tuple(2 * v for v in expected[1:])


def test_one_scored_label_image_serves_many_masks_and_is_left_as_it_was():
    mask_a, labels, roi = _case(1, (64, 32), (64, 32), False, True)
    mask_b = np.ascontiguousarray(mask_a[::-1])
    scored = ScoredLabels.of(labels, roi, (64, 32), "x")
    before = [scored.counted.copy(), scored.positive.copy(), scored.shadow.copy()]
    assert scored.confusion(0, mask_a, "x") == reference_row(0, mask_a, labels, roi)
    assert scored.confusion(0, mask_b, "x") == reference_row(0, mask_b, labels, roi)
    assert all(np.array_equal(a, b) for a, b in zip(before, (scored.counted, scored.positive, scored.shadow),
                                                     strict=True))


def test_a_mask_of_another_size_or_shape_is_one_error():
    scored = ScoredLabels.of(np.zeros((32, 64), np.uint8), None, (64, 32), "x")
    with pytest.raises(OmnibenchError, match="labels were fitted to 64x32"):
        scored.confusion(0, np.zeros((16, 32), np.uint8), "clip frame 0")
    with pytest.raises(OmnibenchError, match="2-D image"):
        mask_size(np.zeros((4, 4, 3), np.uint8), "clip frame 0")


def test_invalid_codes_are_found_at_any_pixel():
    mask = np.zeros((20, 30), np.uint8)
    assert not has_invalid_code(mask)
    for code in LABEL_CODES:
        mask[3, 4] = code
        assert not has_invalid_code(mask)
    for bad in (1, 49, 86, 254):
        mask[19, 29] = bad
        assert has_invalid_code(mask)
        mask[19, 29] = 0
