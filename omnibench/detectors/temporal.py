"""Building blocks of the reconstructed conventional detectors Con1-R, Con2-R, Con3-R.

``docs/reconstructions.md#comparison-methods`` (common notation): grayscale ``G_t``, median-initialised
background ``B``, ``bin(X, T) = 255 [X > T]`` with a fixed ``T`` or Otsu, selective
running-average update, and the open/close morphology of the 2010–2011 methods. All
whole-image OpenCV/numpy calls. RECON throughout (``docs/reconstructions.md#comparison-methods``).
"""

from __future__ import annotations

import cv2
import numpy as np


def to_gray(image: np.ndarray) -> np.ndarray:
    """``G_t``: the ``uint8`` grayscale of a BGR (or already gray) image."""
    return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image


def binarise(difference: np.ndarray, threshold: int, otsu: bool = False) -> np.ndarray:
    """``bin(X, T)``: 255 where the ``uint8`` difference exceeds ``T`` (or Otsu's threshold)."""
    flags = cv2.THRESH_BINARY | (cv2.THRESH_OTSU if otsu else 0)
    _, mask = cv2.threshold(difference, threshold, 255, flags)
    return mask


def background_difference(gray: np.ndarray, background: np.ndarray) -> np.ndarray:
    """``|G_t - B_t|`` as ``uint8`` (rounded, saturated) for a ``float32`` background."""
    return cv2.convertScaleAbs(cv2.absdiff(gray.astype(np.float32), background))


def selective_update(background: np.ndarray, gray: np.ndarray, rate: float, moving: np.ndarray) -> None:
    """Surendra-style update in place: ``B <- rate G + (1 - rate) B`` where ``moving == 0``."""
    cv2.accumulateWeighted(gray, background, rate, mask=cv2.bitwise_not(moving))


def open_then_close(mask: np.ndarray, kernel: np.ndarray, iterations: int) -> np.ndarray:
    """Opening (noise) then closing (holes): Con1-R and Con3-R morphology (3x3, once by default)."""
    if iterations == 0:
        return mask
    opened = cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel, iterations=iterations)
    return cv2.morphologyEx(opened, cv2.MORPH_CLOSE, kernel, iterations=iterations)


def close_then_open(mask: np.ndarray, kernel: np.ndarray, iterations: int) -> np.ndarray:
    """Closing (holes) then opening: Con2-R morphology (3x3, once by default)."""
    if iterations == 0:
        return mask
    closed = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, kernel, iterations=iterations)
    return cv2.morphologyEx(closed, cv2.MORPH_OPEN, kernel, iterations=iterations)


class MedianBackground:
    """Background initialised as the per-pixel temporal median of the first ``frames`` frames.

    ``docs/reconstructions.md#con1-r`` step 1. Until ``frames`` frames were added, :attr:`background` is None.
    """

    def __init__(self, frames: int) -> None:
        self.frames = frames
        self._stack: list[np.ndarray] = []
        self.background: np.ndarray | None = None

    def add(self, gray: np.ndarray) -> None:
        """Add one grayscale frame (ignored once the background exists)."""
        if self.background is not None:
            return
        self._stack.append(gray)
        if len(self._stack) == self.frames:
            self.background = temporal_median(self._stack)
            self._stack = []


def temporal_median(frames: list[np.ndarray]) -> np.ndarray:
    """Per-pixel median of equally shaped ``uint8`` images as ``float32``: ``np.median(np.stack(frames), axis=0)``.

    The same values (the middle sample, or the float64 mean of the two middle ones), computed by sorting each
    pixel's samples where they lie side by side (the frame axis last) with numpy's radix sort for 8-bit data:
    half the time of ``np.median`` over the first axis (0.48 against 0.96 s for 50 frames of 1280x640).
    """
    samples = np.sort(np.stack(frames, axis=-1), axis=-1, kind="stable")
    n = samples.shape[-1]
    if n % 2:
        return samples[..., n // 2].astype(np.float32)
    return ((samples[..., n // 2 - 1].astype(np.float64) + samples[..., n // 2]) / 2.0).astype(np.float32)
