"""A detector followed by a trained classifier: its outputs keep the detections classified as vehicles.

[S2] Sec. III-C feeds "position data of vehicles to the tracking algorithm": the trackers of a
classified detector see only the kept detections. The foreground mask is the detector's own (the
classifier drops blobs, not pixels). The wrapped detector's front end is shared as it is
(``docs/internals.md``, Runner); its foreground model runs again for the classified entry.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from omnibench.classifiers.features import features_of
from omnibench.classifiers.svm import SvmModel
from omnibench.clips.model import ClipInfo
from omnibench.detectors.base import Detector, DetectorOutput

if TYPE_CHECKING:
    from omnibench.detectors.frontend import FrontEndSettings, PreparedFrame


class ClassifiedDetector(Detector):
    """``detector`` whose detections pass ``model``: only those classified as vehicles are kept.

    Parameters
    ----------
    detector : Detector
        The detector whose outputs are filtered.
    model : SvmModel
        The trained classifier.
    """

    def __init__(self, detector: Detector, model: SvmModel) -> None:
        self.inner = detector
        self.model = model
        self.latency = detector.latency
        self.method_kind = detector.method_kind
        self.display_name = detector.display_name

    def reset(self, info: ClipInfo) -> None:
        """Reset the wrapped detector."""
        self.inner.reset(info)

    @property
    def front_end_settings(self) -> FrontEndSettings | None:
        """The wrapped detector's front-end settings."""
        return self.inner.front_end_settings

    def keep(self, output: DetectorOutput | None) -> DetectorOutput | None:
        """``output`` with only the detections the model calls vehicles (the ``classify`` stage timed)."""
        if output is None:
            return None
        import time

        start = time.perf_counter()
        features = features_of(output.mask, output.detections, output.periodic)
        vehicle = self.model.is_vehicle(features) if len(features) else np.zeros(0, dtype=bool)
        kept = tuple(d for d, v in zip(output.detections, vehicle, strict=True) if v)
        stage_ms = {**output.stage_ms, "classify": (time.perf_counter() - start) * 1000.0}
        return replace(output, detections=kept, stage_ms=stage_ms)

    def process(self, frame: np.ndarray, frame_index: int) -> DetectorOutput | None:
        """The wrapped detector's output, classified."""
        return self.keep(self.inner.process(frame, frame_index))

    def process_prepared(self, prepared: PreparedFrame) -> DetectorOutput | None:
        """The wrapped detector's output on a shared front-end image, classified."""
        return self.keep(self.inner.process_prepared(prepared))

    def flush(self) -> list[DetectorOutput]:
        """The wrapped detector's pending outputs, classified."""
        return [out for out in (self.keep(o) for o in self.inner.flush()) if out is not None]
