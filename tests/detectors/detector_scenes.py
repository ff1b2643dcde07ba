"""Synthetic equirect scenes for the detector tests (small, built in memory, deterministic)."""

from __future__ import annotations

import cv2
import numpy as np

from omnibench.clips.model import ClipInfo

WIDTH, HEIGHT = 320, 160
BOX_W, BOX_H = 24, 16


def background_image(seed: int = 1) -> np.ndarray:
    """A static, smoothly textured BGR background."""
    rng = np.random.default_rng(seed)
    noise = rng.integers(0, 256, size=(HEIGHT // 8, WIDTH // 8, 3), dtype=np.uint8)
    smooth = cv2.resize(noise, (WIDTH, HEIGHT), interpolation=cv2.INTER_CUBIC)
    return cv2.addWeighted(smooth, 0.35, np.full_like(smooth, 70), 0.65, 0)


def box_texture() -> np.ndarray:
    """A bright object with 2-px vertical stripes.

    Moving 2 px per frame, every pixel inside it changes at every frame, so that frame
    differencing covers the whole object and not just its leading and trailing edges.
    """
    tex = np.empty((BOX_H, BOX_W, 3), np.uint8)
    stripe = (np.arange(BOX_W) // 2) % 2 == 0
    tex[:, stripe] = (150, 165, 180)
    tex[:, ~stripe] = (250, 240, 230)
    return tex


def scene_frames(n: int, boxes=(), noise_seed: int = 7, noise_sigma: float = 2.0):
    """Frames of the static background plus sensor noise and moving boxes.

    ``boxes`` is a sequence of ``(first_frame, x0, y0, vx)``: from ``first_frame`` on, a
    textured box at ``(x0 + vx (t - first_frame), y0)``, wrapping at the ERP seam.
    Returns the frames and, per frame, the true boxes ``(x, y, w, h)`` with x in [0, W).
    """
    bg = background_image()
    tex = box_texture()
    rng = np.random.default_rng(noise_seed)
    frames, truth = [], []
    for t in range(n):
        frame = bg.astype(np.float32) + rng.normal(0.0, noise_sigma, bg.shape).astype(np.float32)
        frame = np.clip(frame, 0, 255).astype(np.uint8)
        boxes_t = []
        for first, x0, y0, vx in boxes:
            if t < first:
                continue
            x = int(x0 + vx * (t - first)) % WIDTH
            cols = (np.arange(BOX_W) + x) % WIDTH
            frame[y0:y0 + BOX_H, cols] = tex
            boxes_t.append((x, y0, BOX_W, BOX_H))
        frames.append(frame)
        truth.append(boxes_t)
    return frames, truth


def equirect_info(clip_id: str = "synthetic", n: int = 100) -> ClipInfo:
    """ClipInfo of an equirect synthetic clip of ``n`` frames."""
    return ClipInfo(clip_id=clip_id, fps=10.0, frame_size=(WIDTH, HEIGHT), num_frames=n, projection="equirect")


#: Parameters of the behaviour tests. Warm-ups are shortened so the tests stay fast;
#: two detectors need a non-default setting to track a box edge to 2 px, because of
#: what they are (see the tests of their defaults in test_detectors_models.py):
#: GMG at its default decision threshold 0.8 loses the body of a striped object, and
#: Con3-R's default 8-frame group background leaves a trailing ghost of ~ 7 v px.
#: [S1]'s verification step as written keeps only runs of exactly three possible
#: boundary blocks, which a step edge between two constant motions never makes (see
#: test_detectors_block_motion.py), so the behaviour tests run S1 without it.
BEHAVIOUR_PARAMS = {
    "s1_block_motion": {"verification": "none"},
    "gmg": {"initialization_frames": 20, "decision_threshold": 0.6},
    "con1": {"init_frames": 20},
    "con2": {"init_frames": 20},
    "con3": {"model": "running"},
}


def run_detector(detector, info: ClipInfo, frames) -> list:
    """Feed a clip; return the outputs in frame order (look-ahead outputs included)."""
    detector.reset(info)
    outputs = [out for i, f in enumerate(frames) if (out := detector.process(f, i)) is not None]
    outputs.extend(detector.flush())
    return outputs
