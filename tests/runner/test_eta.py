"""The whole run's estimate (omnibench.runner.eta): planned work replaced by exact work, pace, and its display."""

from __future__ import annotations

import pytest

from omnibench.runner import eta, progress
from omnibench.runner.eta import RunEstimate, format_duration


class FakeClock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_time_left_is_the_remaining_work_at_the_pace_so_far():
    clock = FakeClock()
    est = RunEstimate(clock)
    est.plan("generate", 100.0)
    est.plan("detect", 300.0)
    assert est.seconds_left() is None  # nothing done, no pace
    est.begin("generate", 100.0)
    clock.now += 50.0
    est.advance(100.0)  # 100 of 400 in 50 s -> 300 left at 2 per second
    assert est.fraction() == pytest.approx(0.25)
    assert est.seconds_left() == pytest.approx(150.0)


def test_a_stage_replaces_its_plan_with_its_exact_work():
    est = RunEstimate(FakeClock())
    est.plan("detect", 300.0)
    est.plan("readings", 50.0, stages=4)
    assert est.total == pytest.approx(500.0)
    est.begin("detect", 120.0)  # jobs reused from the cache are not work
    assert est.total == pytest.approx(320.0)
    est.begin("readings", 60.0)  # one of the four reading stages started
    assert est.total == pytest.approx(120.0 + 60.0 + 3 * 50.0)
    for _ in range(3):
        est.begin("readings", 0.0)  # the rest were cached
    assert est.total == pytest.approx(180.0)
    est.begin("readings", 10.0)  # a stage beyond the plan only adds its work
    assert est.total == pytest.approx(190.0)


def test_done_never_exceeds_the_total():
    est = RunEstimate(FakeClock())
    est.begin("evaluate", 10.0)
    est.advance(25.0)
    assert est.done == 10.0 and est.fraction() == 1.0


def test_evaluation_work_counts_the_frames_of_its_detect_jobs():
    est = RunEstimate(FakeClock())
    est.know_detect_jobs([("a", 1200), ("b", 1200), ("c", 300)])
    assert est.evaluation_work(["a", "b"]) == pytest.approx(eta.evaluate_work(2400))
    assert est.evaluation_work(["unknown"]) == 0.0


@pytest.mark.parametrize(("seconds", "text"), [(0.4, "0 s"), (42.0, "42 s"), (60.0, "1 min"), (754.0, "13 min"),
                                              (3900.0, "1 h 05 min"), (7199.0, "2 h 00 min"), (-5.0, "0 s")])
def test_durations_read_as_a_person_reads_them(seconds, text):
    assert format_duration(seconds) == text


def test_weights_rank_rendering_above_a_detector_above_an_evaluation():
    assert eta.render_work(1) > eta.pass_work(1, 1) - eta.WEIGHTS["pass"] > eta.evaluate_work(1) > 0
    assert eta.pass_work(10, 6) == pytest.approx(10 * (eta.WEIGHTS["pass"] + 6 * eta.WEIGHTS["detector"]))


def test_plain_progress_prints_the_estimate_at_most_once_a_minute(monkeypatch, capsys):
    clock = FakeClock()
    monkeypatch.setattr(progress.time, "perf_counter", clock)
    run = progress.RunProgress(force_plain=True)
    run.estimate = RunEstimate(clock)
    run.estimate.begin("detect", 1000.0)
    with run:
        run.stage("detecting and tracking", 2)
        run.job_started("p1", "pass one", 100, 500.0)
        run.job_started("p2", "pass two", 100, 500.0)
        clock.now += 30.0
        run.frames("p1", 50)  # 250 of 1000 after 30 s: not a minute since the last line
        clock.now += 40.0
        run.frames("p1", 100)  # 500 of 1000 after 70 s
        run.frames("p2", 10)  # within the minute: no second line
        clock.now += 10.0
        run.job_finished("p1", True)
    lines = [line for line in capsys.readouterr().err.splitlines() if line.startswith("run:")]
    assert lines == ["run: 50% of its frame work done, about 1 min left"]


def test_quiet_progress_prints_no_estimate(monkeypatch, capsys):
    clock = FakeClock()
    monkeypatch.setattr(progress.time, "perf_counter", clock)
    run = progress.RunProgress(quiet=True)
    run.estimate = RunEstimate(clock)
    run.estimate.begin("detect", 100.0)
    with run:
        run.job_started("p", "pass", 10, 100.0)
        clock.now += 120.0
        run.frames("p", 5)
        run.job_finished("p", True)
    assert capsys.readouterr().err == ""
