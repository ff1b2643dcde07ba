"""One-line descriptions of what went wrong in a job (the runner's failure lines and ``job.json``)."""

from __future__ import annotations

import traceback
from pathlib import Path

from omnibench.errors import OmnibenchError, os_error


def describe(error: BaseException) -> str:
    """One line saying what went wrong (and where, for an unexpected exception; the path and a plain reason for an
    error of the operating system)."""
    if isinstance(error, OSError) and error.filename is not None:
        error = os_error(error)
    if isinstance(error, OmnibenchError):
        return f"{error.where}: {error.what}"
    tb = traceback.extract_tb(error.__traceback__)
    where = f" (at {Path(tb[-1].filename).name}:{tb[-1].lineno})" if tb else ""
    return f"{type(error).__name__}: {error}{where}"
