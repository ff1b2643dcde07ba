"""A run on a dask cluster whose scheduler and workers are separate processes, started as one would on a cluster.

``dask scheduler`` and ``dask worker`` are started here on localhost (the console scripts of the ``distributed``
package), the run is made by the ``omnibench`` command line in a third process with ``--executor dask --address``,
and its metrics equal the local run's. See docs/cluster.md. The processes are started by
:mod:`tests.runner.dask_processes`.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

import omnibench
from tests.runner.conftest import metrics_of, tiny_config
from tests.runner.dask_processes import dask_cluster, repo_env

pytestmark = pytest.mark.slow


@pytest.fixture
def own_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A cache of this test's own (the session's shared cache would hand the other runner tests these jobs)."""
    cache = tmp_path / "cache"
    monkeypatch.setenv("OMNIBENCH_CACHE", str(cache))
    return cache


@pytest.fixture
def cluster(tmp_path: Path, own_cache: Path) -> Iterator[tuple[str, list[subprocess.Popen[bytes]]]]:
    """A scheduler and two single-threaded worker processes on localhost (with this test's cache); yields the
    address."""
    with dask_cluster(tmp_path, workers=2) as running:
        yield running


def test_a_run_on_separate_scheduler_and_worker_processes_equals_the_local_run(tmp_path, cluster):
    address, procs = cluster
    cfg = tiny_config(tmp_path)
    local = omnibench.run(cfg, workers=1, output={"runs_dir": str(tmp_path / "local")})
    done = subprocess.run([sys.executable, "-m", "omnibench", "run", str(cfg), "--executor", "dask",
                           "--address", address, "--quiet", "--force"], env=repo_env(), cwd=tmp_path,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert all(p.poll() is None for p in procs), "a dask process ended during the run"
    runs = sorted((tmp_path / "runs").glob("*/metrics.json"))
    assert len(runs) == 1, list((tmp_path).iterdir())
    manifest = (runs[0].parent / "manifest.json").read_text()
    assert '"executor": "dask"' in manifest
    assert metrics_of(runs[0].parent) == metrics_of(local.run_dir)
