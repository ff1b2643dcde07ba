"""A running-average background detector built on omnibench's pipeline (front end and back end shared)."""

from __future__ import annotations

from typing import Annotated, Any

import numpy as np
from pydantic import Field

from omnibench.clips.model import ClipInfo
from omnibench.detectors import PipelineDetector, with_common_parameters
from omnibench_sample_plugin.background import DEFAULT_THRESHOLD, running_average


@with_common_parameters
class RunningAverageDetector(PipelineDetector):
    """Running-average background subtraction: ``|G_t - B_t| > threshold``, ``B`` a running mean of the frames.

    Parameters
    ----------
    threshold : int
        Gray-level difference above which a pixel is foreground.
    rate : float
        Weight of the new frame in the running average.
    """

    display_name = "Running average (sample plugin)"
    method_kind = "other"

    def __init__(
        self,
        *,
        threshold: Annotated[int, Field(ge=0, le=254)] = DEFAULT_THRESHOLD,
        rate: Annotated[float, Field(gt=0, le=1)] = 0.05,
        **common: Any,
    ) -> None:
        super().__init__(**common)
        self.threshold = threshold
        self.rate = rate
        self._background: np.ndarray | None = None

    def start(self, info: ClipInfo) -> None:
        """Forget the background of the last clip."""
        self._background = None

    def foreground(self, image: np.ndarray, frame_index: int) -> tuple[np.ndarray, int]:
        """Threshold the difference to the background, then update it."""
        gray = image.mean(axis=2) if image.ndim == 3 else image.astype(np.float32)
        if self._background is None:
            mask = np.zeros(gray.shape, np.uint8)
        else:
            mask = np.where(np.abs(gray - self._background) > self.threshold, 255, 0).astype(np.uint8)
        self._background = running_average(self._background, gray, self.rate)
        return mask, frame_index
