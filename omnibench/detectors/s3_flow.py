"""[S3]'s detector: Horn–Schunck flow magnitude, running-mean threshold, morphology, blobs.

``docs/reconstructions.md#s3-horn-schunck-flow`` (the MATLAB "track cars using optical flow" pattern that
[S3]'s 13 steps follow), on the shared front end and back end.
"""

from __future__ import annotations

from collections import deque
from typing import Annotated, Any

import cv2
import numpy as np
from pydantic import Field

from omnibench import registry
from omnibench.clips.model import ClipInfo
from omnibench.detectors.horn_schunck import horn_schunck
from omnibench.detectors.pipeline import (
    PipelineDetector,
    with_common_parameters,
)
from omnibench.detectors.temporal import to_gray

_ERODE = cv2.getStructuringElement(cv2.MORPH_RECT, (3, 3))
_CLOSE = cv2.getStructuringElement(cv2.MORPH_RECT, (5, 5))


def fill_holes(mask: np.ndarray) -> np.ndarray:
    """Fill every blob's holes (MATLAB ``imfill holes``): redraw the outer contours filled."""
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    filled = np.zeros_like(mask)
    cv2.drawContours(filled, contours, -1, 255, thickness=cv2.FILLED)
    return filled


@registry.detectors.register("s3_horn_schunck")
@with_common_parameters
class S3HornSchunckDetector(PipelineDetector):
    """[S3] detector: Horn–Schunck flow magnitude above half its running mean, median, erode, close, fill.

    ``docs/reconstructions.md#s3-horn-schunck-flow``: grayscale in [0, 1]; HS flow from frame ``t - ref_delay`` to ``t``
    (:func:`~omnibench.detectors.horn_schunck.horn_schunck`); foreground where
    ``u^2 + v^2 >= threshold_factor * running_mean_t(mean(u^2 + v^2))`` and above
    ``min_flow_sq`` (RECON: without this floor, half of a static scene's noise passes a
    relative threshold); then 3x3 median, 3x3 erosion, 5x5 closing and hole filling
    replace the back end's erode/dilate (``morph_iterations`` and ``kernel_size`` unused);
    then the common ``C_p > T_h`` filter and boxes. The first ``ref_delay`` frames of a
    clip have empty masks.

    Parameters
    ----------
    ref_delay : int
        ``Δ``: frames between the two flow frames ([S3] "varied frame difference delay").
    alpha : float
        HS smoothness weight for [0, 1] intensities (``alpha^2`` in the denominator).
    iterations : int
        HS iterations.
    threshold_factor : float
        Multiple of the running mean of the frame-mean squared flow.
    min_flow_sq : float
        Absolute floor on ``u^2 + v^2`` (RECON).
    """

    display_name = "S3 Horn-Schunck flow (reconstructed)"
    method_kind = "reconstruction"

    def __init__(
        self,
        *,
        ref_delay: Annotated[int, Field(ge=1, le=30)] = 1,
        alpha: Annotated[float, Field(gt=0)] = 1.0,
        iterations: Annotated[int, Field(ge=1, le=500)] = 10,
        threshold_factor: Annotated[float, Field(gt=0)] = 0.5,
        min_flow_sq: Annotated[float, Field(ge=0)] = 1e-4,
        **common: Any,
    ) -> None:
        super().__init__(**common)
        self.ref_delay = ref_delay
        self.alpha = alpha
        self.iterations = iterations
        self.threshold_factor = threshold_factor
        self.min_flow_sq = min_flow_sq
        self._history: deque[np.ndarray] = deque(maxlen=ref_delay)
        self._mean_sum = 0.0
        self._mean_count = 0

    def start(self, info: ClipInfo) -> None:
        """Forget the reference frames and the running mean."""
        self._history = deque(maxlen=self.ref_delay)
        self._mean_sum = 0.0
        self._mean_count = 0

    def morphology(self, mask: np.ndarray) -> np.ndarray:
        """3x3 median, 3x3 erosion, 5x5 closing, hole filling (``docs/reconstructions.md#s3-horn-schunck-flow``)."""
        mask = cv2.erode(cv2.medianBlur(mask, 3), _ERODE)
        return fill_holes(cv2.morphologyEx(mask, cv2.MORPH_CLOSE, _CLOSE))

    def foreground(self, image: np.ndarray, frame_index: int) -> tuple[np.ndarray, int]:
        """Pixels whose squared HS flow exceeds the running threshold."""
        gray = to_gray(image).astype(np.float32) * np.float32(1.0 / 255.0)
        full = len(self._history) == self.ref_delay
        reference = self._history[0] if full else None
        self._history.append(gray)
        if reference is None:
            return np.zeros(gray.shape, np.uint8), frame_index
        u, v = horn_schunck(reference, gray, self.alpha, self.iterations)
        flow_sq = u * u + v * v
        self._mean_sum += float(flow_sq.mean())
        self._mean_count += 1
        threshold = max(self.threshold_factor * self._mean_sum / self._mean_count, self.min_flow_sq)
        return np.where(flow_sq >= threshold, np.uint8(255), np.uint8(0)), frame_index
