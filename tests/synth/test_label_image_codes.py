"""The CDnet codes of a synthetic label image: object over shadow over static, outside the ROI over all."""

from __future__ import annotations

import numpy as np

from omnibench.clips.synth.render import RenderedFrame
from omnibench.clips.synth.truth import label_image


def test_codes_follow_their_precedence_on_every_combination():
    # the eight combinations of (object, shadow, inside the ROI), each at one pixel, in a 4 x 2 reference frame
    obj = np.array([0, 0, 0, 0, 1, 1, 1, 1], bool)
    shadow = np.array([0, 0, 1, 1, 0, 0, 1, 1], bool)
    roi = np.array([0, 1, 0, 1, 0, 1, 0, 1], bool)
    ids = np.where(obj, 7, 0).astype(np.int32)
    labels = label_image(RenderedFrame(None, ids, shadow, []), roi, (4, 2))
    assert labels.dtype == np.uint8 and labels.shape == (2, 4)
    assert labels.ravel().tolist() == [85, 0, 85, 50, 85, 255, 85, 255]


def test_random_frames_match_the_rule_pixel_by_pixel():
    rng = np.random.default_rng(4)
    ids = rng.integers(0, 4, 600).astype(np.int32)
    shadow = rng.random(600) < 0.3
    roi = rng.random(600) < 0.7
    labels = label_image(RenderedFrame(None, ids, shadow, []), roi, (30, 20)).ravel()
    want = np.select([~roi, ids > 0, shadow], [85, 255, 50], 0)
    assert np.array_equal(labels, want)
