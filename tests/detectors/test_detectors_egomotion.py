"""[S2] ego-motion (``docs/reconstructions.md#s2-ego-motion``): bilinear fit, LK tracks, compensation of a panning camera."""

from __future__ import annotations

import cv2
import numpy as np

from omnibench import registry
from omnibench.detectors.egomotion import IDENTITY, apply_bilinear, fit_bilinear, track_features
from tests.detectors.detector_scenes import equirect_info, run_detector

TRUE_MODEL = np.array([1.01, 0.02, -3.0, 1e-4, -0.01, 0.99, 2.0, -2e-4])


def test_bilinear_fit_recovers_a_known_model_despite_outliers():
    rng = np.random.default_rng(0)
    source = rng.uniform(0, 300, (200, 2))
    tx, ty = apply_bilinear(TRUE_MODEL, source[:, 0], source[:, 1])
    target = np.stack([tx, ty], axis=1) + rng.normal(0, 0.05, (200, 2))
    target[:20] += rng.uniform(5, 20, (20, 2))               # 10 % gross outliers (moving objects)
    model, inliers = fit_bilinear(source, target)
    assert np.allclose(model, TRUE_MODEL, rtol=0.02, atol=0.05)
    assert not inliers[:20].any() and inliers[20:].mean() > 0.95


def test_too_few_pairs_give_the_identity():
    model, _ = fit_bilinear(np.zeros((3, 2)), np.ones((3, 2)))
    assert np.array_equal(model, IDENTITY)


def _textured(seed: int = 0, size=(320, 160)) -> np.ndarray:
    rng = np.random.default_rng(seed)
    blocks = rng.integers(0, 256, (size[1] // 8, size[0] // 8, 3), dtype=np.uint8)
    return cv2.GaussianBlur(cv2.resize(blocks, size, interpolation=cv2.INTER_NEAREST), (0, 0), 1.0)


def test_lk_tracks_a_global_shift():
    image = cv2.cvtColor(_textured(), cv2.COLOR_BGR2GRAY)
    moved = np.roll(image, (1, 3), axis=(0, 1))
    p_prev, p_cur = track_features(image, moved)
    inner = (p_prev[:, 0] > 10) & (p_prev[:, 0] < 300) & (p_prev[:, 1] > 10) & (p_prev[:, 1] < 150)
    assert inner.sum() > 50
    assert np.allclose(np.median(p_cur[inner] - p_prev[inner], axis=0), (3, 1), atol=0.1)


def test_panning_camera_is_compensated_where_plain_mog_is_not():
    background = _textured()
    frames = [np.roll(background, 3 * t, axis=1) for t in range(60)]   # ERP pan: 3 px per frame
    info = equirect_info(n=60)
    compensated = run_detector(registry.detectors.create("s2_egomotion_mog"), info, frames)
    plain = run_detector(registry.detectors.create("mog"), info, frames)
    assert sum(len(o.detections) for o in compensated[30:]) == 0
    assert sum(len(o.detections) for o in plain[30:]) > 10
