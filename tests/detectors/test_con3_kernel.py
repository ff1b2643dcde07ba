"""Con3-R's compiled ``mean`` step gives the masks of the whole-image formulation, byte for byte.

The reference below is the numpy / OpenCV formulation of ``docs/reconstructions.md#con3-r`` (float32 mean of
the group's integer sum, ``absdiff``, the channel maximum, ``threshold``) that the detector used before the
compiled loop; the masks and the group state must stay equal over more frames than the group holds.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from omnibench import registry
from omnibench.clips.model import ClipInfo


class ReferenceMean:
    """The ``mean`` group background, one whole-image operation at a time."""

    def __init__(self, group_frames: int, delta: int) -> None:
        self.n, self.delta, self.count = group_frames, delta, 0
        self.ring: np.ndarray | None = None
        self.sum: np.ndarray | None = None

    def step(self, image: np.ndarray) -> np.ndarray:
        pixels = image if image.ndim == 3 else image[..., None]
        if self.ring is None:
            self.ring = np.zeros((self.n, *pixels.shape), np.uint8)
            self.sum = np.zeros(pixels.shape, np.int32)
        if self.count == 0:
            mask = np.zeros(pixels.shape[:2], np.uint8)
        else:
            mean = self.sum.astype(np.float32)
            mean *= np.float32(1.0 / min(self.count, self.n))
            diff = cv2.absdiff(pixels.astype(np.float32), mean)
            h, w = pixels.shape[:2]
            largest = cv2.reduce(diff.reshape(-1, pixels.shape[2]), 1, cv2.REDUCE_MAX).reshape(h, w)
            mask = cv2.threshold(largest, self.delta, 255, cv2.THRESH_BINARY)[1].astype(np.uint8)
        slot = self.count % self.n
        if self.count >= self.n:
            self.sum -= self.ring[slot]
        self.ring[slot] = pixels
        self.sum += pixels
        self.count += 1
        return mask


def _frames(seed: int, count: int, shape: tuple[int, ...]) -> list[np.ndarray]:
    """Noisy frames with a bright square moving over a textured background (values near every threshold)."""
    rng = np.random.default_rng(seed)
    base = rng.integers(0, 256, shape, dtype=np.int16)
    frames = []
    for k in range(count):
        frame = base + rng.integers(-30, 31, shape)
        frame[10:30, 5 + 4 * k:25 + 4 * k] += 90
        frames.append(np.clip(frame, 0, 255).astype(np.uint8))
    return frames


@pytest.mark.parametrize("group_frames", [1, 3, 8])
@pytest.mark.parametrize("delta", [0, 25, 120])
@pytest.mark.parametrize("shape", [(48, 96, 3), (48, 96)])
def test_masks_equal_the_whole_image_formulation(group_frames, delta, shape):
    detector = registry.detectors.create("con3", {"model": "mean", "group_frames": group_frames, "delta": delta})
    detector.start(ClipInfo(clip_id="c", fps=10.0, frame_size=(shape[1], shape[0]), num_frames=20,
                            projection="erp"))
    reference = ReferenceMean(group_frames, delta)
    masks = 0
    for k, frame in enumerate(_frames(group_frames + delta, 20, shape)):
        mask, index = detector.foreground(frame, k)
        want = reference.step(frame)
        assert index == k and mask.dtype == np.uint8 and mask.shape == shape[:2]
        assert np.array_equal(mask, want), f"frame {k}"
        masks += int(np.count_nonzero(mask))
    assert np.array_equal(detector._sum, reference.sum) and np.array_equal(detector._ring, reference.ring)
    assert masks > 0


def test_the_background_mean_is_float32_rounded_as_before():
    """Sums whose mean is not exact in float32 (n = 3) sit right at delta: only the float32 product decides."""
    detector = registry.detectors.create("con3", {"model": "mean", "group_frames": 3, "delta": 1})
    detector.start(ClipInfo(clip_id="c", fps=10.0, frame_size=(4, 1), num_frames=4, projection="erp"))
    reference = ReferenceMean(3, 1)
    frames = [np.array([[[1, 2, 2], [0, 0, 1], [255, 254, 254], [7, 8, 8]]], np.uint8) for _ in range(3)]
    frames.append(np.array([[[3, 3, 3], [2, 2, 2], [253, 253, 252], [9, 9, 10]]], np.uint8))
    for k, frame in enumerate(frames):
        assert np.array_equal(detector.foreground(frame, k)[0], reference.step(frame))
