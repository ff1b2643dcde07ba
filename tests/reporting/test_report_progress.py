"""Rebuilding a report says what it is doing: every section, and inside the longer ones every figure and table read.

The progress lines come from ``build_report(step=...)``: ``section k/n: <hook>`` as a hook starts, then
``section k/n: <hook>: <what>`` for its sub-steps (``SectionContext.step``), then the figure and report files.
"""

from __future__ import annotations

import re
import shutil

from omnibench.reporting.report import build_report


def test_every_section_and_its_sub_steps_are_announced_in_order(scene_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(scene_run, run)
    lines: list[str] = []
    build_report(run, step=lines.append)

    sections = [line for line in lines if re.fullmatch(r"section \d+/\d+: [\w ]+", line)]
    total = int(sections[0].split("/")[1].split(":")[0])
    assert [int(s.split()[1].split("/")[0]) for s in sections] == list(range(1, total + 1))
    # a sub-step follows its own section's line, before the next section starts
    current = None
    subs = []
    for line in lines:
        if line in sections:
            current = line
        elif line.startswith("section "):
            assert current is not None and line.startswith(current + ": "), line
            subs.append(line[len(current) + 2:])
    assert "figure 1/3: proposed" in subs
    assert "figure 2/3: all methods, frame level" in subs and "figure 3/3: all methods, object level" in subs
    assert "reading the track, detection and match tables" in subs
    assert "figure 1/2: example tracks" in subs and "figure 2/2: distribution" in subs
    assert any(s.startswith("choosing the cases of proposed") for s in subs)
    assert any(s.startswith("cutting ") and "crops from clip scene" in s for s in subs)
    assert any(s.startswith("drawing 4 frames of scene") for s in subs)
    assert lines[-2:] == ["writing report.html", "writing summary.md"]
