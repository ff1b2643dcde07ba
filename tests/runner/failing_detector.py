"""A detector that fails on its fifth frame (runner failure handling tests)."""

from __future__ import annotations

from omnibench.detectors.base import Detector


class FailingDetector(Detector):
    """Raise on the fifth frame (test component)."""

    display_name = "Failing detector (test component)"

    def reset(self, info) -> None:
        self.n = 0

    def process(self, frame, frame_index):
        self.n += 1
        if self.n == 5:
            raise RuntimeError("synthetic failure on frame 5")
        return None
