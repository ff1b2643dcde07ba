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


_REPORT: list[str] = []


@pytest.fixture
def bench_report():
    """Record a result line; every line is printed in the terminal summary (visible without ``-s``)."""
    return _REPORT.append


def pytest_terminal_summary(terminalreporter):
    """Print the result lines the benchmarks recorded with :func:`bench_report`."""
    if _REPORT:
        terminalreporter.section("benchmark results")
        for line in _REPORT:
            terminalreporter.write_line(line)
