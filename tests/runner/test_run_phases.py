"""The phases of a run: wall and CPU seconds of each, in the manifest and on the console's last lines."""

from __future__ import annotations

import json
import time

import pytest
from rich.console import Console

import omnibench
from omnibench.errors import OmnibenchError
from omnibench.manifest import PHASES, Manifest, PhaseTime
from omnibench.runner.executors import LocalExecutor, SerialExecutor
from omnibench.runner.outcome import RunOutcome
from omnibench.runner.phases import PhaseClock, phase_line
from omnibench.runner.summary import print_summary
from tests.runner.conftest import tiny_config


def _busy(n: int) -> int:
    """CPU work in a worker (module level: picklable)."""
    total = 0
    for i in range(n):
        total += i * i % 7
    return total


@pytest.mark.slow
def test_a_run_records_every_phase_within_its_wall_time(tmp_path, shared_cache):
    cfg = tiny_config(tmp_path)
    cfg.write_text(cfg.read_text().replace("formats: []", "formats: [md]"))
    t0 = time.perf_counter()
    outcome = omnibench.run(cfg, workers=2)
    wall = time.perf_counter() - t0
    assert outcome.status == "finished"
    phases = Manifest.load(outcome.run_dir).phases
    assert [p.name for p in phases] == [p for p in PHASES if p != "train"]  # no classifiers, no training
    assert all(p.wall_s >= 0 and p.cpu_s >= 0 for p in phases)
    assert sum(p.wall_s for p in phases) <= wall
    by_name = {p.name: p for p in phases}
    assert by_name["detect"].wall_s > 0 and by_name["generate"].wall_s > 0
    # the detectors ran in two worker processes: their CPU seconds reach the phase, not only this process's
    assert by_name["detect"].cpu_s > 0.2 * by_name["detect"].wall_s
    assert tuple(outcome.phases) == phases
    raw = json.loads((outcome.run_dir / "manifest.json").read_text())["extra"]["phases"]
    assert [p["name"] for p in raw] == [p for p in PHASES if p != "train"]


@pytest.mark.slow
def test_a_repeated_run_records_its_own_phases(tmp_path, shared_cache):
    cfg = tiny_config(tmp_path)
    first = omnibench.run(cfg, workers=1)
    again = omnibench.run(cfg, workers=1, run_dir=first.run_dir / "again")
    phases = Manifest.load(again.run_dir).phases
    assert [p.name for p in phases] == [p for p in PHASES if p not in ("report", "train")]  # formats: [] writes no report
    assert again.computed == 0 and {p.name: p for p in phases}["detect"].wall_s < 5


@pytest.mark.slow
def test_worker_cpu_seconds_count_the_jobs_run_in_worker_processes():
    pool = LocalExecutor(2)
    try:
        pool.submit("a", _busy, 500_000)
        pool.submit("b", _busy, 500_000)
        values = dict((key, value) for key, value, _ in pool.results())
    finally:
        pool.close()
    assert values == {"a": _busy(500_000), "b": _busy(500_000)}  # the job's own value, unwrapped
    t0 = time.process_time()
    _busy(500_000)
    one = time.process_time() - t0
    assert pool.worker_cpu_seconds > 0.5 * one
    serial = SerialExecutor()
    serial.submit("c", _busy, 1000)
    assert [v for _, v, _ in serial.results()] == [_busy(1000)] and serial.worker_cpu_seconds == 0.0


def test_phase_clock_adds_worker_cpu_and_records_a_phase_that_raises():
    phases: list[PhaseTime] = []
    worker = iter([10.0, 12.5])
    clock = PhaseClock(phases, lambda: next(worker))
    with pytest.raises(ValueError), clock.phase("detect"):
        raise ValueError("boom")
    assert [p.name for p in phases] == ["detect"]
    assert 2.5 <= phases[0].cpu_s < 3.5 and phases[0].wall_s >= 0


def test_phase_line_known_answer():
    phases = [PhaseTime("generate", 43.2, 40.0), PhaseTime("open clips", 0.31, 0.3), PhaseTime("detect", 125.4, 120.0),
              PhaseTime("evaluate", 8.24, 8.0), PhaseTime("report", 20.0, 19.0)]
    assert phase_line(phases) == ("phases: generate 43 s, open clips 0.3 s, detect 2 min 5 s, evaluate 8.2 s, "
                                  "report 20 s (3 min 17 s wall, 3 min 7 s CPU)")
    assert phase_line([]) is None


def test_summary_prints_the_phase_line(tmp_path):
    outcome = RunOutcome(tmp_path, "finished", phases=[PhaseTime("detect", 2.0, 1.5), PhaseTime("report", 0.5, 0.5)])
    console = Console(record=True, width=200)
    print_summary(outcome, console)
    lines = console.export_text().splitlines()
    assert "phases: detect 2.0 s, report 0.5 s (2.5 s wall, 2.0 s CPU)" in lines


def test_phase_json_round_trip_and_malformed_phases():
    phase = PhaseTime("combine", 3.14159, 2.5)
    assert PhaseTime.from_json(json.loads(json.dumps(phase.to_json()))) == phase
    bad = Manifest(config={}, config_hash="h", config_source="s", extra={"phases": [{"name": "detect"}]})
    with pytest.raises(OmnibenchError, match="extra.phases"):
        _ = bad.phases
    assert Manifest(config={}, config_hash="h", config_source="s").phases == ()
