"""SIGKILL of a real ``omnibench run`` at each stage boundary, then ``--resume``: the metrics of an uninterrupted run
(timings excluded), every stored file readable, no worker process left behind."""

from __future__ import annotations

import json
import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from omnibench import rundir
from tests.faults.cases import CONFIG
from tests.runner.conftest import metrics_of

pytestmark = pytest.mark.slow

#: Seconds any one step (a run, a resume, the wait for a progress line) may take.
STEP_TIMEOUT = 300


def _start(args: list[str], cache: Path) -> tuple[subprocess.Popen, queue.Queue]:
    env = {**os.environ, "OMNIBENCH_CACHE": str(cache)}
    proc = subprocess.Popen([sys.executable, "-m", "omnibench", *args], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    lines: queue.Queue = queue.Queue()

    def pump() -> None:
        for line in proc.stderr:
            lines.put(line)
        lines.put(None)

    threading.Thread(target=pump, daemon=True).start()
    return proc, lines


def _wait_for(lines: queue.Queue, pattern: str) -> str:
    deadline = time.monotonic() + STEP_TIMEOUT
    seen = []
    while time.monotonic() < deadline:
        line = lines.get(timeout=STEP_TIMEOUT)
        if line is None:
            raise AssertionError(f"the run ended before {pattern!r}: {''.join(seen)}")
        seen.append(line)
        if re.search(pattern, line):
            return line
    raise AssertionError(f"no {pattern!r} within {STEP_TIMEOUT} s")


def _finish(proc: subprocess.Popen) -> int:
    return proc.wait(timeout=STEP_TIMEOUT)


def _children(pid: int) -> list[int]:
    """Every descendant of ``pid`` (from /proc)."""
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        for task in Path(f"/proc/{p}/task").glob("*"):
            try:
                kids = [int(k) for k in (task / "children").read_text().split()]
            except OSError:
                continue
            out.extend(kids)
            todo.extend(kids)
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _every_file_readable(run_dir: Path) -> None:
    import pandas as pd

    for f in run_dir.rglob("*"):
        if f.is_file():
            assert not f.name.startswith("."), f"temporary file left behind: {f}"
            if f.suffix == ".json":
                json.loads(f.read_text())
            elif f.suffix == ".parquet":
                pd.read_parquet(f)


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> dict:
    root = tmp_path_factory.mktemp("kill-ref")
    (root / "c.yaml").write_text(CONFIG.replace("formats: []", "formats: [md]"))
    proc, _ = _start(["run", str(root / "c.yaml"), "--run-dir", str(root / "run"), "--workers", "1"], root / "cache")
    assert _finish(proc) == 0
    return metrics_of(root / "run")


@pytest.mark.parametrize(("stage", "workers"), [
    (r"^generating synthetic clips: ", 1),
    (r"^detecting and tracking: ", 1),
    (r"^evaluating: ", 1),
    (r"^detecting and tracking: ", 2),
])
def test_sigkill_at_a_stage_boundary_then_resume(reference, tmp_path, stage, workers):
    config = tmp_path / "c.yaml"
    config.write_text(CONFIG.replace("formats: []", "formats: [md]"))
    run = tmp_path / "run"
    proc, lines = _start(["run", str(config), "--run-dir", str(run), "--workers", str(workers)], tmp_path / "cache")
    _wait_for(lines, stage)
    kids = _children(proc.pid)
    if workers > 1:
        assert kids, "the pool has no worker process to watch"
    os.kill(proc.pid, signal.SIGKILL)  # the main process only: its workers must notice and exit by themselves
    proc.wait(timeout=STEP_TIMEOUT)
    deadline = time.monotonic() + 15
    while any(_alive(k) for k in kids) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not [k for k in kids if _alive(k)], "worker processes outlived the killed run"
    status = json.loads((run / rundir.MANIFEST).read_text())["status"]
    assert status == "running"
    _every_file_readable(run)
    resumed, _ = _start(["run", "--resume", str(run), "--workers", str(workers)], tmp_path / "cache")
    assert _finish(resumed) == 0
    _every_file_readable(run)
    assert json.loads((run / rundir.MANIFEST).read_text())["status"] == "finished"
    assert (run / "summary.md").is_file()
    assert metrics_of(run) == reference


def test_sigkill_while_reporting_leaves_an_unfinished_run_that_resume_finishes(reference, tmp_path):
    config = tmp_path / "c.yaml"
    config.write_text(CONFIG.replace("formats: []", "formats: [html, md]"))
    run = tmp_path / "run"
    proc, _ = _start(["run", str(config), "--run-dir", str(run), "--workers", "1", "--quiet"], tmp_path / "cache")
    deadline = time.monotonic() + STEP_TIMEOUT
    while time.monotonic() < deadline and proc.poll() is None:
        manifest = run / rundir.MANIFEST
        if manifest.is_file() and '"status": "reporting"' in manifest.read_text():
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=STEP_TIMEOUT)
    status = json.loads((run / rundir.MANIFEST).read_text())["status"]
    assert status in ("reporting", "finished")  # "finished" only when the kill came after the last report file
    resumed, _ = _start(["run", "--resume", str(run), "--workers", "1", "--quiet"], tmp_path / "cache")
    assert _finish(resumed) == 0
    assert json.loads((run / rundir.MANIFEST).read_text())["status"] == "finished"
    assert (run / "report.html").is_file() and (run / "summary.md").is_file()
    assert metrics_of(run) == reference
