"""A hook that runs last is called after the others, and its section and notes keep their places in the report."""

from __future__ import annotations

from omnibench.reporting.assemble import assemble
from omnibench.reporting.content import Section
from omnibench.reporting.sections import RunSection, SectionContext, remove_section, report_entries, section_of
from omnibench.rundir import RunDirectory


def test_only_the_failure_cases_run_last():
    assert [e.key for e in report_entries() if e.runs_last] == [RunSection.FAILURE_CASES]


def test_a_hook_run_last_keeps_its_section_and_notes_in_place(scene_run):
    calls: list[str] = []

    def late(ctx: SectionContext) -> Section:
        calls.append("late")
        ctx.notes.append("note of the late hook")
        return Section("late-one", "Called last, shown first")

    def early(ctx: SectionContext) -> Section:
        calls.append("early")
        ctx.notes.append("note of the early hook")
        return Section("early-one", "Called first, shown after")

    def later(ctx: SectionContext) -> Section:
        calls.append("later")
        ctx.notes.append("note of the later hook")
        return Section("later-one", "Called after early, shown last")

    section_of(RunSection.PER_CLIP, order=11.0, runs_last=True)(late)
    section_of(RunSection.PER_CLIP, order=11.5)(early)
    section_of(RunSection.PER_CLIP, order=11.7)(later)
    lines: list[str] = []
    try:
        content = assemble(RunDirectory(scene_run), with_strip=False, step=lines.append)
    finally:
        for hook in (late, early, later):
            remove_section(hook)
    assert calls == ["early", "later", "late"]
    ids = [s.section_id for s in content.sections]
    assert ids.index("detection-rate") < ids.index("late-one") < ids.index("early-one") < ids.index("later-one") \
        < ids.index("failure-cases")
    mine = [n for n in content.notes if n.startswith("note of the")]
    assert mine == ["note of the late hook", "note of the early hook", "note of the later hook"]
    announced = [line.split(": ", 1)[1] for line in lines if line.startswith("section ") and line.count(": ") == 1]
    assert announced[-2:] == ["late", "failure_cases_section"]  # called last, in section order among themselves
