"""A dask cluster of separate processes on localhost, started as one would on a cluster (docs/cluster.md).

``dask scheduler`` and ``dask worker`` (the console scripts of the ``distributed`` package) are started with the
repository on the path; each worker is one process of one thread, as omnibench's jobs are single-threaded. Used by
``tests/runner/test_dask_cluster.py`` and ``benchmarks/test_bench_dask_workers.py``.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def dask_command() -> list[str]:
    """The ``dask`` console script beside this interpreter (or on the path); the test fails without it."""
    found = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
    if found is None:
        pytest.fail("the dask console script (package distributed) is not installed")
    return [found]


def repo_env(extra: Mapping[str, str] | None = None) -> dict[str, str]:
    """This process's environment with the repository first on ``PYTHONPATH`` and ``extra`` set."""
    path = os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")]))
    return {**os.environ, "PYTHONPATH": path, **(extra or {})}


def stop(procs: list[subprocess.Popen[bytes]]) -> None:
    """Stop ``procs`` (last started first) with SIGINT, killing any that has not ended within 20 s."""
    for proc in reversed(procs):
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    for proc in reversed(procs):
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def wait_for_workers(address: str, count: int, timeout: float = 90.0) -> None:
    """Return once the scheduler at ``address`` has ``count`` workers (raise after ``timeout`` seconds)."""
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


@contextmanager
def dask_cluster(folder: Path, workers: int, env: Mapping[str, str] | None = None
                 ) -> Iterator[tuple[str, list[subprocess.Popen[bytes]]]]:
    """A scheduler and ``workers`` single-threaded worker processes on localhost; yields the address and processes.

    Parameters
    ----------
    folder : Path
        The processes' working folder; their logs go to ``folder / "dask-logs"``.
    workers : int
        How many ``dask worker`` processes to start (one thread each).
    env : mapping, optional
        Variables set for every process besides :func:`repo_env`'s (``OMNIBENCH_CACHE``).
    """
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = dask_command()
    logs = folder / "dask-logs"
    logs.mkdir(parents=True, exist_ok=True)
    environment = repo_env(env)
    procs: list[subprocess.Popen[bytes]] = []
    try:
        procs.append(subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                       "--no-dashboard"], env=environment, cwd=folder,
                                      stdout=(logs / "scheduler.log").open("wb"), stderr=subprocess.STDOUT))
        for i in range(workers):
            procs.append(subprocess.Popen([*dask, "worker", address, "--nworkers", "1", "--nthreads", "1",
                                           "--no-dashboard", "--name", f"w{i}"], env=environment, cwd=folder,
                                          stdout=(logs / f"worker{i}.log").open("wb"), stderr=subprocess.STDOUT))
        wait_for_workers(address, workers)
        yield address, procs
    finally:
        stop(procs)
