"""The report's timing section: mean time per frame by stage beside [P]'s figure, the per-frame totals.

Shared stages (measured once per frame for several jobs of one pass over a clip) are marked in
the table; each method's times hold their full cost (``docs/metrics.md``, ``timing``).
"""

from __future__ import annotations

from omnibench.evaluation.families.timing import Timing
from omnibench.reporting import tidy
from omnibench.reporting.content import Section, TableBlock
from omnibench.reporting.figures.timing import timing_figure
from omnibench.reporting.sections.contract import SectionContext, section_of


@section_of(Timing, order=50)
def timing_section(ctx: SectionContext) -> Section:
    """The stage figure and the per-frame total table; why there is none when no stage time was recorded."""
    run, ev = ctx.run, ctx.evaluation
    section = Section("timing", "Time per frame by stage")
    frame = tidy.timing_frame(ev)
    if frame.empty:
        warmup = ev.settings.timing_warmup_frames
        section.intro = ("No stage times were recorded: every clip is shorter than the timing warm-up "
                         f"(evaluation.timing_warmup_frames = {warmup}); see the notes." if warmup else
                         "No stage times were recorded.")
        return section
    sizes = {m.label: tuple(m.timing.image_sizes[0]) for m in ev.methods.values() if m.timing.image_sizes}
    detector_of = {m.label: m.detector for m in ev.methods.values()}
    section.figures.append(timing_figure(frame, ctx.paper, run.manifest.cpu_model, sizes, ctx.styles,
                                         detector_of))
    table = tidy.timing_summary_table(ev)
    note = ("Shared stages ran once per frame for several detectors of one pass over the clip (x: jobs per "
            "measurement); each method's times hold their full cost.") \
        if "shared stages" in table and table["shared stages"].astype(bool).any() else ""
    section.tables.append(TableBlock("timing-table", "Per-frame total time", table, note))
    return section
