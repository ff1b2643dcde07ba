"""Detectors whose foreground step is one OpenCV ``BackgroundSubtractor``.

``docs/gmm.md`` (OpenCV 5 subtractors and their defaults). The subtractor is
created anew at every :meth:`~omnibench.detectors.base.Detector.reset`, so nothing of
one clip reaches the next.
"""

from __future__ import annotations

from abc import abstractmethod

import cv2
import numpy as np

from omnibench.clips.model import ClipInfo
from omnibench.detectors.pipeline import PipelineDetector

#: Seed of OpenCV's global RNG at every clip start (sample-based subtractors draw from it).
RNG_SEED = 0


class SubtractorDetector(PipelineDetector):
    """A :class:`PipelineDetector` whose foreground is ``subtractor.apply(image, learningRate)``.

    Parameters
    ----------
    learning_rate : float or None
        Passed to ``apply``; None = the subtractor's automatic rate (``-1``).
    """

    #: Sample-based subtractors draw from per-thread RNGs: run them on one thread.
    single_threaded: bool = False

    def __init__(self, *, learning_rate: float | None = None, **common) -> None:
        super().__init__(**common)
        self.learning_rate = -1.0 if learning_rate is None else float(learning_rate)
        self._subtractor = None

    @abstractmethod
    def create_subtractor(self):
        """A fresh, configured OpenCV subtractor."""

    def start(self, info: ClipInfo) -> None:
        """Seed OpenCV's RNG and build a fresh subtractor."""
        cv2.setRNGSeed(RNG_SEED)
        self._subtractor = self.create_subtractor()

    def foreground(self, image: np.ndarray, frame_index: int) -> tuple[np.ndarray, int]:
        """The subtractor's mask of this frame."""
        if not self.single_threaded:
            return self._subtractor.apply(image, learningRate=self.learning_rate), frame_index
        threads = cv2.getNumThreads()
        cv2.setNumThreads(1)
        try:
            return self._subtractor.apply(image, learningRate=self.learning_rate), frame_index
        finally:
            cv2.setNumThreads(threads)
