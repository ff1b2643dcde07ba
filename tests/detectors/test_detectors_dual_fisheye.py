"""End to end through the front end's dual-fisheye -> ERP conversion ([P] Sec. II-C, ``docs/reconstructions.md#lens-model``)."""

from __future__ import annotations

import functools

import cv2
import numpy as np
import pytest

from omnibench import registry
from omnibench.camera.dualfisheye import erp_to_fisheye
from omnibench.camera.seam import wrapped_dx
from omnibench.clips.camera import calibration_for
from omnibench.clips.model import ClipInfo
from tests.detectors.detector_scenes import background_image, run_detector

WIDTH, HEIGHT = 640, 320
START, FRAMES = 100, 116
BOX = (48, 32)


@functools.cache
def _dual_fisheye_clip(x0: int):
    """Dual-fisheye frames (default THETA layout) of an ERP scene with one striped box moving 4 px/frame."""
    info = ClipInfo("df", 10.0, (WIDTH, HEIGHT), FRAMES, "dual_fisheye")
    calib = calibration_for(info)
    background = cv2.resize(background_image(), (WIDTH, HEIGHT), interpolation=cv2.INTER_CUBIC)
    stripes = (np.arange(BOX[0]) // 4) % 2 == 0
    texture = np.empty((BOX[1], BOX[0], 3), np.uint8)
    texture[:, stripes] = (215, 225, 235)
    texture[:, ~stripes] = (255, 250, 245)
    rng = np.random.default_rng(0)
    noisy = [np.clip(background + rng.normal(0, 2, background.shape), 0, 255).astype(np.uint8) for _ in range(8)]
    frames, truth = [], []
    for t in range(FRAMES):
        erp = noisy[t % len(noisy)].copy()    # sensor noise, eight patterns in turn
        box = None
        if t >= START:
            x = (x0 + 4 * (t - START)) % WIDTH
            erp[170:170 + BOX[1], (np.arange(BOX[0]) + x) % WIDTH] = texture
            box = (x, 170, *BOX)
        frames.append(erp_to_fisheye(erp, calib))
        truth.append(box)
    return info, frames, truth


@pytest.mark.parametrize(("x0", "where"), [(200, "front lens"), (600, "rear lens, across the ERP seam")])
def test_box_in_dual_fisheye_frames_is_found_in_erp(x0, where):
    info, frames, truth = _dual_fisheye_clip(x0)
    outputs = run_detector(registry.detectors.create("proposed", {"processing_width": WIDTH}), info, frames)
    assert all(o.image_size == (WIDTH, HEIGHT) and o.periodic for o in outputs)
    for out in outputs[START + 4:]:
        (det,) = out.detections
        x, y, w, h = truth[out.frame_index]
        # two resamplings (ERP -> fisheye -> ERP) blur the edges by about a pixel
        left = wrapped_dx(det.box.x, x, WIDTH)
        assert max(abs(left), abs(left + det.box.w - w), abs(det.box.y - y), abs(det.box.h - h)) <= 3, where
