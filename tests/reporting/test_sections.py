"""Report sections are hooks of the metric families and of the run; assemble only orders them."""

from __future__ import annotations

import dataclasses
import re

import pytest

from omnibench.evaluation.families.cdnet_pixel import CdnetPixel
from omnibench.evaluation.families.detection_rate import DetectionRate
from omnibench.evaluation.families.false_positives import FalsePositives
from omnibench.evaluation.families.lighting import Lighting
from omnibench.evaluation.families.localisation import Localisation
from omnibench.evaluation.families.motion import MotionDetectionRate
from omnibench.evaluation.families.timing import Timing
from omnibench.evaluation.families.tracking import Tracking
from omnibench.reporting.assemble import assemble
from omnibench.reporting.content import Section
from omnibench.reporting.markdown import render_markdown
from omnibench.reporting.sections import RunSection, SectionContext, remove_section, report_entries, section_of
from omnibench.rundir import RunDirectory

#: The built-in entries in report order (the order of the report before sections were hooks).
BUILT_IN = [
    (DetectionRate, False), (RunSection.FAILURE_CASES, False), (FalsePositives, False),
    (RunSection.OPERATING_CURVES, False), (RunSection.S2, False), (Tracking, False),
    (Timing, False), (MotionDetectionRate, True), (Lighting, True), (Localisation, True), (CdnetPixel, True),
    (Tracking, True), (RunSection.PER_CLIP, False), (RunSection.OVERLAY, False),
]
#: Sections of the scene run's report in order (no sweep: no operating curves; lighting and per clip stay empty:
#: no lighting event, one clip).
ALL_IDS = ["detection-rate", "failure-cases", "false-positives", "tracking", "timing", "motion", "lighting", "localisation", "pixel",
           "mot", "per-clip", "overlay"]
SCENE_IDS = [i for i in ALL_IDS if i not in ("lighting", "per-clip")]


def _ids(content) -> list[str]:
    return [s.section_id for s in content.sections if not s.empty]


def _html_ids(html: str) -> list[str]:
    return re.findall(r'<section id="([^"]+)">', html)


def test_built_in_entries_come_in_the_previous_order():
    assert [(e.key, e.draws_table) for e in report_entries()] == BUILT_IN
    orders = [e.order for e in report_entries()]
    assert orders == sorted(orders)


@pytest.mark.slow
def test_built_in_sections_of_a_run_come_in_the_previous_order(scene_run):
    content = assemble(RunDirectory(scene_run))
    assert _ids(content) == SCENE_IDS
    assert [s.section_id for s in content.sections] == ALL_IDS
    assert [s.section_id for s in assemble(RunDirectory(scene_run), with_strip=False).sections] == ALL_IDS[:-1]


@pytest.mark.slow
def test_a_hook_of_a_family_shows_in_the_report_at_its_order(scene_run):
    def throw_away(ctx: SectionContext) -> Section:
        assert ctx.primary == "proposed" and "mog2" in ctx.evaluation.methods
        ctx.notes.append("throw-away note")
        return Section("throw-away", "Throw-away section", f"{len(ctx.evaluation.methods)} methods")

    section_of(Localisation, order=55)(throw_away)
    try:
        content = assemble(RunDirectory(scene_run), with_strip=False)
        text = render_markdown(content, "figures")
    finally:
        remove_section(throw_away)
    ids = _ids(content)
    assert ids.index("timing") < ids.index("throw-away") < ids.index("motion")
    assert "Throw-away section" in text and "3 methods" in text and "throw-away note" in content.notes
    assert text.index("Time per frame by stage") < text.index("Throw-away section") < text.index("Moving and waiting")
    assert "throw-away" not in _ids(assemble(RunDirectory(scene_run), with_strip=False))  # removed again


def test_a_hook_that_draws_its_family_table_replaces_the_generic_one(scene_run):
    def own_table(ctx: SectionContext) -> Section:
        return Section("own-localisation", "Localisation, drawn by its own hook", "its own")

    section_of(Localisation, order=5, draws_table=True)(own_table)
    try:
        ids = _ids(assemble(RunDirectory(scene_run), with_strip=False))
        keys = [(e.key, e.draws_table) for e in report_entries()]
    finally:
        remove_section(own_table)
    assert ids[0] == "own-localisation" and "localisation" not in ids
    assert (Localisation, True) in keys and keys.count((Localisation, True)) == 1
    assert [(e.key, e.draws_table) for e in report_entries()] == BUILT_IN


def test_a_hook_returning_none_is_left_out(scene_run):
    def nothing(ctx: SectionContext) -> None:
        return None

    section_of(RunSection.PER_CLIP, order=71)(nothing)
    try:
        content = assemble(RunDirectory(scene_run), with_strip=False)
    finally:
        remove_section(nothing)
    assert [s.section_id for s in content.sections] == ALL_IDS[:-1]


def test_the_html_page_keeps_the_section_order(scene_run):
    from omnibench.reporting.html_page import render_html

    html = render_html(assemble(RunDirectory(scene_run), with_strip=False))
    found = [i for i in _html_ids(html) if i in SCENE_IDS]
    assert found == SCENE_IDS[:-1]


def test_a_section_key_is_a_family_class_or_a_run_section():
    with pytest.raises(TypeError, match="MetricFamily class or a RunSection"):
        section_of("detection_rate", order=1)  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        section_of(Section, order=1)  # type: ignore[arg-type]


def test_the_context_is_frozen(scene_run):
    run = RunDirectory(scene_run)
    ctx = SectionContext(run=run, evaluation=run.evaluation, styles=None, paper=None, primary="proposed",  # type: ignore[arg-type]
                         components={}, notes=[])
    with pytest.raises(dataclasses.FrozenInstanceError):
        ctx.primary = "mog2"  # type: ignore[misc]
