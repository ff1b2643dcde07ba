"""Shared benchmark fixtures."""

from __future__ import annotations

import cv2
import pytest


@pytest.fixture
def one_opencv_thread():
    """Run the benchmark with OpenCV on one thread (per-core numbers), restoring the thread count after."""
    before = cv2.getNumThreads()
    cv2.setNumThreads(1)
    yield
    cv2.setNumThreads(before)
