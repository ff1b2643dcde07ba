"""A run on a dask cluster whose scheduler and workers are separate processes, started as one would on a cluster.

``dask scheduler`` and ``dask worker`` are started here on localhost (the console scripts of the ``distributed``
package), the run is made by the ``omnibench`` command line in a third process with ``--executor dask --address``,
and its metrics equal the local run's. See docs/sweeps.md (running on a cluster).
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

import omnibench
from tests.runner.conftest import metrics_of, tiny_config

REPO = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def _dask_command() -> list[str]:
    found = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
    if found is None:
        pytest.fail("the dask console script (package distributed) is not installed")
    return [found]


def _env() -> dict[str, str]:
    path = os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")]))
    return {**os.environ, "PYTHONPATH": path}


def _stop(procs: list[subprocess.Popen[bytes]]) -> None:
    for proc in reversed(procs):
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    for proc in reversed(procs):
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def _wait_for_workers(address: str, count: int, timeout: float = 90.0) -> None:
    from distributed import Client

    deadline = time.monotonic() + timeout
    while True:
        try:
            with Client(address, timeout="5s") as client:
                client.wait_for_workers(count, timeout=max(1.0, deadline - time.monotonic()))
                return
        except (OSError, TimeoutError):
            if time.monotonic() > deadline:
                raise
            time.sleep(0.5)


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
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = _dask_command()
    logs = tmp_path / "dask-logs"
    logs.mkdir()
    procs: list[subprocess.Popen[bytes]] = []
    try:
        procs.append(subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                       "--no-dashboard"], env=_env(), cwd=tmp_path,
                                      stdout=(logs / "scheduler.log").open("wb"), stderr=subprocess.STDOUT))
        for i in range(2):
            procs.append(subprocess.Popen([*dask, "worker", address, "--nworkers", "1", "--nthreads", "1",
                                           "--no-dashboard", "--name", f"w{i}"], env=_env(), cwd=tmp_path,
                                          stdout=(logs / f"worker{i}.log").open("wb"), stderr=subprocess.STDOUT))
        _wait_for_workers(address, 2)
        yield address, procs
    finally:
        _stop(procs)


def test_a_run_on_separate_scheduler_and_worker_processes_equals_the_local_run(tmp_path, cluster):
    address, procs = cluster
    cfg = tiny_config(tmp_path)
    local = omnibench.run(cfg, workers=1, output={"runs_dir": str(tmp_path / "local")})
    done = subprocess.run([sys.executable, "-m", "omnibench", "run", str(cfg), "--executor", "dask",
                           "--address", address, "--quiet", "--force"], env=_env(), cwd=tmp_path,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert all(p.poll() is None for p in procs), "a dask process ended during the run"
    runs = sorted((tmp_path / "runs").glob("*/metrics.json"))
    assert len(runs) == 1, list((tmp_path).iterdir())
    manifest = (runs[0].parent / "manifest.json").read_text()
    assert '"executor": "dask"' in manifest
    assert metrics_of(runs[0].parent) == metrics_of(local.run_dir)
