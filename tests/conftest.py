"""Shared test fixtures: the data root of the real clips, and finished runs of a small hand-made clip."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tests.reporting.scene_runs import make_run
from tests.sweeps.sweep_runs import make_sweep_run


@pytest.fixture(scope="session")
def data_root() -> Path:
    """The real clips' data root (``OMNIBENCH_DATA``); tests needing it are skipped, with the reason, when unset."""
    root = os.environ.get("OMNIBENCH_DATA")
    if not root or not Path(root).is_dir():
        pytest.skip("real clips not available: set OMNIBENCH_DATA to the data root (CI uses ../shared/data)")
    return Path(root)


@pytest.fixture(scope="session")
def scene_run(tmp_path_factory) -> Path:
    """A finished run of the scene clip (proposed + paper_kalman, mog2)."""
    return make_run(tmp_path_factory.mktemp("scene_run"))


@pytest.fixture(scope="session")
def scene_run_variant(tmp_path_factory) -> Path:
    """The same run with a different ``proposed`` parameter (stronger erosion/dilation)."""
    return make_run(tmp_path_factory.mktemp("scene_run_variant"), name="scene_variant",
                    proposed_params="{morph_iterations: 3}")


@pytest.fixture(scope="session")
def sweep_run(tmp_path_factory) -> Path:
    """A finished sweep run (proposed at four ``T_h``, Con1 at two thresholds) with report.html and summary.md."""
    return make_sweep_run(tmp_path_factory.mktemp("sweep_run"), formats="[html, md]")
