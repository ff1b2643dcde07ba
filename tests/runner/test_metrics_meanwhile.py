"""``metrics.json`` and ``jobs.json`` are written in a thread after the combination while the readings start: the
run's files are the same, the readings' metrics.json lands last, and a failed write is still the run's error."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import pytest

import omnibench
from omnibench import rundir
from omnibench.errors import StorageError
from omnibench.manifest import PHASES, Manifest
from omnibench.runner import run as run_module
from tests.runner.conftest import tiny_config


def test_writing_waits_and_raises_its_error():
    seen: list[str] = []

    def slow() -> None:
        time.sleep(0.2)
        seen.append(threading.current_thread().name)

    with run_module._Writing(slow):
        assert seen == []  # not waited for yet
    assert len(seen) == 1 and seen[0].startswith("omnibench-metrics")  # leaving the block waited

    def broken() -> None:
        raise StorageError("metrics.json", "disk full")

    with pytest.raises(StorageError, match="disk full"):
        with run_module._Writing(broken):
            pass
    written = run_module._Writing(broken)
    with pytest.raises(StorageError):
        written.wait()
    with pytest.raises(KeyError):  # the block's own exception goes on, the write's is left behind
        with run_module._Writing(broken):
            raise KeyError("the block's")


def test_the_readings_metrics_replace_the_first_in_order(tmp_path, shared_cache, monkeypatch):
    """The combination's metrics.json is still being written when the readings end; the one with the readings'
    verdicts waits for it, so it is the one that stays."""
    readings_done = threading.Event()
    make_readings = run_module.make_readings

    def readings(*args, **kwargs):
        try:
            return make_readings(*args, **kwargs)
        finally:
            readings_done.set()

    calls: list[tuple[str, float, float, int]] = []
    original = rundir.write_metrics

    def write_metrics(run_dir, evaluation):
        start = time.perf_counter()
        if (Path(run_dir) / "manifest.json").is_file() and not any(c[0] == str(run_dir) for c in calls):
            assert readings_done.wait(60)  # the run's first: held until its readings are made, and a bit more
            time.sleep(0.3)
        path = original(run_dir, evaluation)
        calls.append((str(run_dir), start, time.perf_counter(), len(evaluation.claims)))
        return path

    monkeypatch.setattr(run_module, "make_readings", readings)
    monkeypatch.setattr(rundir, "write_metrics", write_metrics)
    outcome = omnibench.run(tiny_config(tmp_path, seconds=3, readings=True), workers=1)
    assert outcome.status == "finished", outcome.failures
    main = sorted((c for c in calls if c[0] == str(outcome.run_dir)), key=lambda c: c[2])
    assert len(main) == 2  # the combination's, then the one with the readings' verdicts
    assert main[1][1] >= main[0][2]  # the second began once the first was written
    stored = json.loads((outcome.run_dir / "metrics.json").read_text())
    assert any(c.get("readings") for c in stored["claims"])  # the file is the readings' one
    assert (outcome.run_dir / "jobs.json").is_file()
    names = [phase.name for phase in Manifest.load(outcome.run_dir).phases]
    assert names == [name for name in PHASES if name in names] and "combine" in names  # each phase once, in order


def test_a_failed_metrics_write_fails_the_run(tmp_path, shared_cache, monkeypatch):
    def write_metrics(run_dir, evaluation):
        raise StorageError(str(run_dir / "metrics.json"), "no space left on device")

    monkeypatch.setattr(rundir, "write_metrics", write_metrics)
    with pytest.raises(StorageError, match="no space left"):
        omnibench.run(tiny_config(tmp_path, seconds=3), workers=1)
