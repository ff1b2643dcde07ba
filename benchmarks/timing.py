"""Timing helper shared by the benchmarks: the best of several runs (least disturbed by other work)."""

from __future__ import annotations

import time
from collections.abc import Callable


def best_ms(fn: Callable[[], object], repeats: int, clock: Callable[[], float] = time.perf_counter) -> float:
    """Shortest of ``repeats`` calls of ``fn`` in milliseconds on ``clock`` (wall time by default)."""
    best = float("inf")
    for _ in range(repeats):
        t0 = clock()
        fn()
        best = min(best, clock() - t0)
    return best * 1000.0
