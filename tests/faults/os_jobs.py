"""Job functions for the OS-error and Ctrl-C tests of the executors (importable by spawned worker processes)."""

from __future__ import annotations

import errno
import signal
import time

from omnibench.errors import StorageError, os_error


def sigint_ignored() -> bool:
    """True when this worker process ignores SIGINT."""
    return signal.getsignal(signal.SIGINT) is signal.SIG_IGN


def disk_full(path: str) -> None:
    """Raise the StorageError a full disk gives while writing ``path``."""
    raise os_error(OSError(errno.ENOSPC, "No space left on device"), path, kind=StorageError)


def sleep(seconds: float) -> float:
    """Sleep ``seconds``, then return them."""
    time.sleep(seconds)
    return seconds
