"""Shared test fixtures: the data root of the real clips, and a dummy component for registry tests."""

from __future__ import annotations

import os
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def data_root() -> Path:
    """The real clips' data root (``OMNIBENCH_DATA``); tests needing it are skipped, with the reason, when unset."""
    root = os.environ.get("OMNIBENCH_DATA")
    if not root or not Path(root).is_dir():
        pytest.skip("real clips not available: set OMNIBENCH_DATA to the data root (CI uses ../shared/data)")
    return Path(root)
