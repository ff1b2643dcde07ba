"""The report's tracking section ([P] Figs. 17 and 18): estimated vs detected positions over time, their spread.

The tracking numbers follow reconstructed definitions ([P] Sec. V-B; RECON, ``docs/metrics.md``,
``tracking``). The position differences are read from each job's track, detection and match
tables (:mod:`omnibench.reporting.positions`); a job whose tables are gone gets a note.
"""

from __future__ import annotations

import pandas as pd

from omnibench.errors import OmnibenchError
from omnibench.evaluation.families.tracking import Tracking
from omnibench.evaluation.results import RunEvaluation
from omnibench.reporting import tidy
from omnibench.reporting.content import Section, TableBlock
from omnibench.reporting.figures.tracking import position_difference_distribution, position_difference_over_time
from omnibench.reporting.positions import position_differences, with_labels
from omnibench.reporting.sections.contract import SectionContext, section_of
from omnibench.rundir import RunDirectory


@section_of(Tracking, order=40)
def tracking_section(ctx: SectionContext) -> Section:
    """The position-difference figures and the tracking table of every detector + tracker."""
    styles, paper = ctx.styles, ctx.paper
    section = Section("tracking", "Estimated vs detected positions ([P] Figs. 17 and 18)")
    table = tidy.tracking_table(ctx.evaluation)
    if table.empty:
        section.intro = "No tracker ran on a clip with ground-truth identities."
        return section
    ctx.step("reading the track, detection and match tables")
    diffs = _all_differences(ctx.run, ctx.evaluation, ctx.notes)
    if not diffs.empty:
        ctx.step("figure 1/2: example tracks")
        section.figures.append(position_difference_over_time(diffs, styles, paper))
        ctx.step("figure 2/2: distribution")
        section.figures.append(position_difference_distribution(diffs, styles, paper))
    section.tables.append(TableBlock("tracking-table", "Tracking accuracy per detector + tracker", table,
                                     "Columns marked [P] are the paper's Sec. V-B values (reference)."))
    return section


def _all_differences(run: RunDirectory, ev: RunEvaluation, notes: list[str]) -> pd.DataFrame:
    """The position differences of every detector + tracker on every clip, each job's tables read once."""
    parts = []
    for m in tidy.tracker_methods(ev):
        for entry in run.eval_jobs():
            if entry.detector != m.detector or m.tracker not in entry.trackers:
                continue
            try:
                (w, _), periodic = run.image_size(entry)
                tables = run.detect_tables(entry, [m.tracker])  # detections and tracks in one read
                diffs = position_differences(tables.tracks[m.tracker], tables.detections,
                                             run.matches(entry, m.tracker), float(w) if periodic else None)
            except OmnibenchError as exc:
                notes.append(f"position differences of {m.label} on {entry.clip_id} not shown: {exc.where}: {exc.what}")
                continue
            parts.append(with_labels(diffs, m.detector, m.tracker, entry.clip_id))
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()
