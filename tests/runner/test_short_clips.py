"""A clip shorter than a warm-up or a detector's initialisation says so (the run's notes, ``docs/metrics.md``)."""

from __future__ import annotations

import json

import omnibench
from omnibench.evaluation.short_clips import initialisation_frames, short_clip_notes
from tests.runner.conftest import native_clip_config


def test_notes_name_each_warm_up_the_clip_is_too_short_for():
    assert initialisation_frames("con1", {}) == {"init_frames": 50}  # the default, filled in
    assert initialisation_frames("con2", {"init_frames": 5}) == {"init_frames": 5}
    assert initialisation_frames("mog2", {}) == {}  # a GMM's history is not an initialisation (module docstring)
    notes = short_clip_notes("c", 9, detector="con1", detector_label="Con1", warmup_frames=9, timing_warmup_frames=10)
    assert notes == [
        "c: the scoring warm-up (evaluation.warmup_frames = 9) is not shorter than the clip's 9 frames: no frame is "
        "scored",
        "c: the timing warm-up (evaluation.timing_warmup_frames = 10) is not shorter than the clip's 9 frames: no "
        "stage time is recorded (lower it to time short clips)",
        "c: Con1 needs the median background of its first init_frames frames (init_frames = 50) and the clip has 9 "
        "frames: its background is never used on this clip (lower init_frames)"]
    assert short_clip_notes("c", 60, detector="con1", warmup_frames=9, timing_warmup_frames=10) == []
    assert short_clip_notes("c", 50, detector="con1") == [
        "c: con1 needs the median background of its first init_frames frames (init_frames = 50) and the clip has 50 "
        "frames: its background is never used on this clip (lower init_frames)"]


def test_a_run_on_a_short_clip_warns_and_its_notes_and_report_say_why(tmp_path, shared_cache, capsys):
    cfg = native_clip_config(tmp_path, name="short", detector="con1", num_frames=9,
                             evaluation="timing_warmup_frames: 10")
    outcome = omnibench.run(cfg, workers=1)
    assert outcome.status == "finished"
    captured = capsys.readouterr()
    out = captured.out + captured.err
    warnings = [line for line in out.splitlines() if line.startswith("warning: ")]
    assert any("timing warm-up (evaluation.timing_warmup_frames = 10) is not shorter than the clip's 9 frames" in w
               for w in warnings)
    assert any("con1 needs the median background" in w and "(init_frames = 50)" in w for w in warnings)
    notes = json.loads((outcome.run_dir / "metrics.json").read_text())["methods"]["con1"]["notes"]
    assert sum("timing warm-up" in n for n in notes) == 1 and sum("init_frames = 50" in n for n in notes) == 1
    summary = (outcome.run_dir / "summary.md").read_text()
    assert "No stage times were recorded: every clip is shorter than the timing warm-up" in summary
    assert "init_frames = 50" in summary
