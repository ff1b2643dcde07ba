"""Job functions for the executor fault tests (importable by spawned worker processes)."""

from __future__ import annotations

import os
import signal


def square(x: int) -> int:
    """``x * x``."""
    return x * x


def die() -> None:
    """Kill this worker process with SIGKILL (a crash: no exception, no result)."""
    os.kill(os.getpid(), signal.SIGKILL)
