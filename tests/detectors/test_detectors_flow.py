"""Horn–Schunck flow (``docs/reconstructions.md#s3-horn-schunck-flow``) and the [S3] detector's morphology."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from omnibench.detectors.horn_schunck import horn_schunck, hs_gradients
from omnibench.detectors.s3_flow import fill_holes


def _smooth_image(seed: int = 0, size: int = 96) -> np.ndarray:
    rng = np.random.default_rng(seed)
    image = cv2.GaussianBlur(rng.random((size, size)).astype(np.float32), (0, 0), 3)
    return (image - image.min()) / (image.max() - image.min())


@pytest.mark.parametrize(("dx", "dy"), [(1, 0), (0, 1), (-1, 1)])
def test_horn_schunck_recovers_a_one_pixel_shift(dx, dy):
    first = _smooth_image()
    second = np.roll(first, (dy, dx), axis=(0, 1))
    u, v = horn_schunck(first, second, alpha=0.05, iterations=300)
    inner = (slice(20, 76), slice(20, 76))
    assert np.median(u[inner]) == pytest.approx(dx, abs=0.1)
    assert np.median(v[inner]) == pytest.approx(dy, abs=0.1)


def test_gradients_of_a_ramp_and_of_a_brightness_step():
    ramp = np.tile(np.arange(10, dtype=np.float32), (8, 1))
    ix, iy, it = hs_gradients(ramp, ramp + 2)
    assert np.allclose(ix[:-1, :-1], 1) and np.allclose(iy[:-1, :-1], 0) and np.allclose(it, 2)


def test_static_frames_have_zero_flow():
    image = _smooth_image(1)
    u, v = horn_schunck(image, image)
    assert not u.any() and not v.any()


def test_fill_holes_fills_only_enclosed_background():
    mask = np.zeros((30, 30), np.uint8)
    mask[5:21, 5:21] = 255
    mask[8:18, 8:18] = 0             # a ring, 16 x 16 outside
    filled = fill_holes(mask)
    assert filled[12, 12] == 255 and filled[25, 25] == 0
    assert cv2.countNonZero(filled) == 16 * 16
