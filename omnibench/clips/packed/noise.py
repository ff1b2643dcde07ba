"""Sensor noise as a stored bank: a frame is its noise-free image plus a window of the bank, saturated to 8 bits.

The renderer draws Gaussian sensor noise once per clip, as a signed integer image larger
than the frame, and adds a window of it at a per-frame offset (``docs/frames.md``). The
same bank and offsets are written into the packed frame store, so the reader adds
exactly the noise the renderer added without drawing a random number.

``cv2.add(clean, signed, dtype=CV_8U)`` of an 8-bit frame and a signed bank is
``clip(clean + signed, 0, 255)``, exact in integers. Splitting the bank into its
positive part ``p = clip(signed, 0, 255)`` and its negative part ``n = clip(-signed, 0, 255)``
(at most one of them is non-zero at a pixel) gives the same bytes with two saturating
8-bit operations, ``(clean ⊕ p) ⊖ n``: where ``n = 0`` the subtraction changes nothing,
and where ``p = 0`` the addition changes nothing; a noise value beyond ±255 saturates
either way.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import cv2
import numpy as np

#: ``(dy, dx)``: top-left corner of the bank window added to one frame.
NoiseOffset = tuple[int, int]


@dataclass(frozen=True, eq=False)
class NoiseBank:
    """A clip's sensor noise in BGR channel order, split into its positive and negative parts.

    Parameters
    ----------
    positive, negative : ndarray
        ``uint8`` arrays ``(Hb, Wb, 3)``, larger than the frame: ``clip(±noise, 0, 255)``.
    """

    positive: np.ndarray
    negative: np.ndarray

    @classmethod
    def from_signed(cls, signed_bgr: np.ndarray) -> NoiseBank:
        """The bank of a signed integer noise image ``(Hb, Wb, 3)`` in BGR order."""
        signed = np.asarray(signed_bgr)
        return cls(np.clip(signed, 0, 255).astype(np.uint8), np.clip(-signed.astype(np.int32), 0, 255).astype(np.uint8))

    @property
    def shape(self) -> tuple[int, int]:
        """``(Hb, Wb)`` of the bank."""
        return int(self.positive.shape[0]), int(self.positive.shape[1])

    def fits(self, frame_shape: tuple[int, int], offset: NoiseOffset) -> bool:
        """Whether the window of a frame of ``frame_shape`` ``(H, W)`` at ``offset`` lies inside the bank."""
        (h, w), (dy, dx) = frame_shape, offset
        return 0 <= dy and 0 <= dx and dy + h <= self.shape[0] and dx + w <= self.shape[1]

    def add_to(self, clean: np.ndarray, offset: NoiseOffset, out: np.ndarray | None = None) -> np.ndarray:
        """``clip(clean + noise window at offset, 0, 255)`` as a new ``uint8`` array (``clean`` is not modified).

        With ``out`` (a C-contiguous ``uint8`` array of ``clean``'s shape, e.g. rows of a larger frame) the
        sum is written there and ``out`` returned. Rows ``r0:r1`` of a frame at ``(dy, dx)`` are the rows
        of ``clean[r0:r1]`` at ``(dy + r0, dx)``: the add is per pixel.
        """
        h, w = clean.shape[:2]
        dy, dx = offset
        out = cv2.add(clean, self.positive[dy:dy + h, dx:dx + w], dst=out)
        return cv2.subtract(out, self.negative[dy:dy + h, dx:dx + w], dst=out)


@dataclass(frozen=True, eq=False)
class SensorFrame:
    """One frame at the sensor: the noise-free 8-bit image, the clip's noise bank and this frame's window.

    ``clean`` is the last deterministic stage of the renderer (exposure, drift gain, rain,
    vignetting, 8-bit saturation, BGR order; ``docs/frames.md``); :attr:`image` is the frame
    the detectors see.

    Parameters
    ----------
    clean : ndarray
        ``uint8`` ``(H, W, 3)`` BGR, not modified afterwards.
    bank : NoiseBank or None
        The clip's noise bank; None for a noise-free sensor.
    offset : tuple of int
        ``(dy, dx)`` of the bank window of this frame (``(0, 0)`` without a bank).
    """

    clean: np.ndarray
    bank: NoiseBank | None = None
    offset: NoiseOffset = (0, 0)

    @cached_property
    def image(self) -> np.ndarray:
        """The noisy ``uint8`` BGR frame (computed once)."""
        return self.clean if self.bank is None else self.bank.add_to(self.clean, self.offset)
