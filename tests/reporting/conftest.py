"""Fixtures for the reporting tests: real run directories (:mod:`tests.reporting.scene_runs`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.reporting.scene_runs import cache_at, make_run, scene_config, write_scene_clip


@pytest.fixture(scope="session")
def xss_run(tmp_path_factory) -> Path:
    """A run whose clip is called ``<script>alert(1)</script>`` (set in the config)."""
    return make_run(tmp_path_factory.mktemp("xss_run"), name="xss", clip_id="<script>alert(1)</script>")


@pytest.fixture(scope="session")
def failed_run(tmp_path_factory) -> Path:
    """A run with the scene clip and an unreadable video: the runner finishes the rest and records the failure."""
    from omnibench.api import run

    folder = tmp_path_factory.mktemp("failed_run")
    broken = folder / "broken.mp4"
    broken.write_bytes(b"not a video at all")
    config = scene_config(folder, write_scene_clip(folder / "clip"))
    config.write_text(config.read_text().replace("clips:\n", f"clips:\n  - path: {broken}\n", 1))
    with cache_at(folder / "cache"):
        outcome = run(config, workers=1, executor="local")
    assert outcome.status == "failed"
    return Path(outcome.run_dir)
