"""Progress of the phases without frames (combining, reporting) and the frame total of a clip being generated."""

from __future__ import annotations

import re

from omnibench.runner.plan import ClipRef
from omnibench.runner.progress import RunProgress
from omnibench.runner.work import generated_frames


def test_a_generated_clip_counts_the_frames_of_its_length():
    ref = ClipRef("c", "k", "synthetic", "", None, {"scene": "sunny", "seed": 1, "seconds": 2.5, "fps": 8.0,
                                                    "size": None})
    assert generated_frames(ref) == 20
    default = ClipRef("c", "k", "synthetic", "", None, {"scene": "sunny", "seed": 1, "seconds": None, "fps": None,
                                                        "size": None})
    assert generated_frames(default) == 600  # the preset's 60 s at 10 fps


def test_steps_print_one_line_each_with_the_seconds_since_their_phase_began(capsys):
    progress = RunProgress(force_plain=True)
    progress.step("combining", "reading 2 job evaluations")
    progress.step("combining", "writing metrics.json")
    progress.step("report", "writing report.html")
    lines = capsys.readouterr().err.splitlines()
    assert [re.sub(r"\[\d+\.\d s\]", "[t]", line) for line in lines] == [
        "combining [t]: reading 2 job evaluations", "combining [t]: writing metrics.json",
        "report [t]: writing report.html"]
    assert lines[0].startswith("combining [0.0 s]") and lines[2].startswith("report [0.0 s]")


def test_steps_are_quiet_with_quiet(capsys):
    progress = RunProgress(quiet=True)
    progress.step("report", "writing report.html")
    assert capsys.readouterr().err == ""
