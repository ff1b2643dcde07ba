"""Con1-R, Con2-R, Con3-R on a static textured scene with sensor noise sigma = 2 (the audit in their module docstrings).

After its initialisation (Con1/Con2: the 50-frame median background; Con3: the 8-frame
group) each reconstruction, at its defaults, must find almost no foreground: sensor noise
is not where their false positives come from. Measured here: the raw foreground (no
morphology, no contour filter) covers at most 1e-5 of the pixels, and with the
default back end there is no detection at all. The same scene with sigma = 8 does give
foreground, so the figure is a property of the noise level, not of a blind detector.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from omnibench import registry
from tests.detectors.detector_scenes import HEIGHT, WIDTH, equirect_info

FRAMES, JUDGED_FROM = 80, 55  # Con1/Con2 initialise on frames 0-49
RAW = {"morph_iterations": 0, "min_contour_length": 0}


def _static_frames(sigma: float, n: int = FRAMES) -> list[np.ndarray]:
    """A full-range (0-255) smooth colour texture plus Gaussian sensor noise, rounded and clipped."""
    rng = np.random.default_rng(1)
    texture = cv2.resize(rng.integers(0, 256, (HEIGHT // 4, WIDTH // 4, 3), dtype=np.uint8), (WIDTH, HEIGHT),
                         interpolation=cv2.INTER_CUBIC)
    noise = np.random.default_rng(7)
    return [np.clip(texture + noise.normal(0.0, sigma, texture.shape), 0, 255).round().astype(np.uint8)
            for _ in range(n)]


def _judged(name: str, params: dict, frames: list[np.ndarray]):
    detector = registry.detectors.create(name, params)
    detector.reset(equirect_info(n=len(frames)))
    outputs = [out for i, f in enumerate(frames) if (out := detector.process(f, i)) is not None] + detector.flush()
    return [o for o in outputs if o.frame_index >= JUDGED_FROM]


@pytest.mark.parametrize("name", ["con1", "con2", "con3"])
def test_static_textured_scene_with_sigma_2_noise_has_almost_no_foreground(name):
    frames = _static_frames(2.0)
    raw = _judged(name, RAW, frames)
    assert len(raw) == FRAMES - JUDGED_FROM
    assert np.mean([np.count_nonzero(o.mask) / o.mask.size for o in raw]) <= 1e-5
    assert sum(len(o.detections) for o in _judged(name, {}, frames)) == 0


@pytest.mark.parametrize("name", ["con1", "con2", "con3"])
def test_strong_noise_does_give_foreground(name):
    raw = _judged(name, {**RAW, "group_gap": None} if name == "con3" else RAW, _static_frames(8.0, n=60))
    assert np.mean([np.count_nonzero(o.mask) / o.mask.size for o in raw]) > 1e-4
