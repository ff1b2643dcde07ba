"""Fixtures of the sweep tests: one real sweep run of the scene clip, with its report."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.sweeps.sweep_runs import make_sweep_run


@pytest.fixture(scope="session")
def sweep_run(tmp_path_factory) -> Path:
    """A finished sweep run (proposed at four ``T_h``, Con1 at two thresholds) with report.html and summary.md."""
    return make_sweep_run(tmp_path_factory.mktemp("sweep_run"), formats="[html, md]")
