"""One-line descriptions of what went wrong in a job (the runner's failure lines and ``job.json``)."""

from __future__ import annotations

import traceback
from pathlib import Path

from omnibench.errors import OmnibenchError


def describe(error: BaseException) -> str:
    """One line saying what went wrong (and where, for an unexpected exception)."""
    if isinstance(error, OmnibenchError):
        return f"{error.where}: {error.what}"
    tb = traceback.extract_tb(error.__traceback__)
    where = f" (at {Path(tb[-1].filename).name}:{tb[-1].lineno})" if tb else ""
    return f"{type(error).__name__}: {error}{where}"
