"""Con2-R: background subtraction with three-frame differencing (Chen, Zhu, Zhu, ICFITME 2010), reconstructed.

[P] Sec. V-C compares against this method by citation only; omnibench
reconstructs it (RECON, ``docs/reconstructions.md#con2-r``). The symmetric three-frame difference of
frame ``t`` needs frame ``t + 1``: the detector has a latency of one frame, and every
output carries the index (and front-end times) of the frame it describes.

Audit against that reconstruction: its steps 1-4 are implemented as written. On a
static textured scene with sensor noise sigma = 2 the raw foreground after initialisation
covers no pixel (measured; the test allows 1e-5, ``tests/detectors/test_con_static_noise.py``). On the sunny scene (seed 1,
frames 50-299) 69 % of its false positives lie within 8 px of an annotated object without
their centre on it (fragments, attached shadows, the background term's trails), 19 % on
places an object held during the median initialisation, 6 % on cast shadows and 6 %
elsewhere on the static background (2 % in lighting events). Kept as reconstructed.
"""

from __future__ import annotations

import time
from typing import Annotated, Any

import cv2
import numpy as np
from pydantic import Field

from omnibench import registry
from omnibench.clips.model import ClipInfo
from omnibench.detectors.frontend import PreparedFrame
from omnibench.detectors.pipeline import (
    Foreground,
    PipelineDetector,
    with_common_parameters,
)
from omnibench.detectors.temporal import (
    MedianBackground,
    background_difference,
    binarise,
    close_then_open,
    selective_update,
    to_gray,
)

GrayThreshold = Annotated[int, Field(ge=0, le=254)]


@registry.detectors.register("con2")
@with_common_parameters
class Con2Detector(PipelineDetector):
    """Con2-R (Chen 2010, reconstructed): three-frame difference OR background difference, one frame late.

    ``docs/reconstructions.md#con2-r``: ``M_3 = bin(|G_t - G_{t-1}|, T) AND bin(|G_{t+1} - G_t|, T)``,
    ``M_b = bin(|G_t - B_t|, T_b)`` with ``B`` the median of the first ``init_frames``
    frames (``M_b`` empty until then) updated by ``B <- a G_t + (1 - a) B`` where
    ``M_3 = 0``; ``M = M_3 OR M_b``; a closing then an opening (``morph_iterations`` times
    each, ``kernel_size`` square; default: 3x3 once) replace the back end's erode/dilate. The output for
    frame ``t`` is returned when frame ``t + 1`` is fed; :meth:`flush` returns the last
    frame's, whose three-frame term is empty (no next frame), as is frame 0's.

    Parameters
    ----------
    init_frames : int
        ``N0``: frames of the median background initialisation.
    difference_threshold : int
        ``T``: threshold of both frame differences (gray levels).
    background_threshold : int
        ``T_b``: background-difference threshold (gray levels).
    otsu : bool
        Use Otsu's threshold instead of ``T`` and ``T_b``.
    update_rate : float
        ``a`` of the selective running average.
    """

    display_name = "Con2 (Chen 2010, reconstructed)"
    method_kind = "reconstruction"
    latency = 1

    def __init__(
        self,
        *,
        init_frames: Annotated[int, Field(ge=1, le=500)] = 50,
        difference_threshold: GrayThreshold = 20,
        background_threshold: GrayThreshold = 20,
        otsu: bool = False,
        update_rate: Annotated[float, Field(gt=0, le=1)] = 0.05,
        **common: Any,
    ) -> None:
        super().__init__(**common)
        self.init_frames = init_frames
        self.difference_threshold, self.background_threshold = difference_threshold, background_threshold
        self.otsu = otsu
        self.update_rate = update_rate
        self._init: MedianBackground | None = None
        self._previous: np.ndarray | None = None
        self._pending: tuple[np.ndarray, int] | None = None
        self._pending_ms: dict[str, float] = {}

    def start(self, info: ClipInfo) -> None:
        """Forget the background and the frame buffer."""
        self._init = MedianBackground(self.init_frames)
        self._previous = None
        self._pending = None
        self._pending_ms = {}

    def morphology(self, mask: np.ndarray) -> np.ndarray:
        """Closing then opening (``docs/reconstructions.md#con2-r``)."""
        return close_then_open(mask, self.back.kernel, self.back.morph_iterations)

    def foreground_of(self, prepared: PreparedFrame) -> Foreground | None:
        """Feed frame ``t``; return the foreground of frame ``t - 1`` with its front-end times (None for the first)."""
        stage_ms = dict(prepared.stage_ms)
        start = time.perf_counter()
        result = self.foreground(prepared.image, prepared.frame_index)
        previous_ms, self._pending_ms = self._pending_ms, stage_ms
        if result is None:
            return None
        previous_ms["background"] = (time.perf_counter() - start) * 1000.0
        return Foreground(*result, previous_ms)

    def flush_foreground(self) -> list[Foreground]:
        """The foreground of the clip's last frame (no look-ahead available)."""
        if self._pending is None:
            return []
        start = time.perf_counter()
        mask, index = self._pair(None)
        stage_ms, self._pending_ms = self._pending_ms, {}
        stage_ms["background"] = (time.perf_counter() - start) * 1000.0
        return [Foreground(mask, index, stage_ms)]

    def foreground(self, image: np.ndarray, frame_index: int) -> tuple[np.ndarray, int] | None:
        """Buffer frame ``t`` and return the mask of frame ``t - 1`` (None for the first frame)."""
        gray = to_gray(image)
        if self._pending is None:
            self._pending = (gray, frame_index)
            return None
        return self._pair(gray, frame_index)

    def _pair(self, following: np.ndarray | None, following_index: int = -1) -> tuple[np.ndarray, int]:
        """Mask of the buffered frame given the next one (None at the end of the clip)."""
        gray, index = self._pending
        self._pending = None if following is None else (following, following_index)
        previous, self._previous = self._previous, gray
        if previous is None or following is None:
            three_frame = np.zeros_like(gray)
        else:
            three_frame = cv2.bitwise_and(
                binarise(cv2.absdiff(gray, previous), self.difference_threshold, self.otsu),
                binarise(cv2.absdiff(following, gray), self.difference_threshold, self.otsu))
        background = self._init.background
        if background is None:
            self._init.add(gray)
            return three_frame, index
        changed = binarise(background_difference(gray, background), self.background_threshold, self.otsu)
        selective_update(background, gray, self.update_rate, three_frame)
        return cv2.bitwise_or(three_frame, changed), index
