"""The report's tracking section ([P] Figs. 17 and 18): estimated vs detected positions over time, their spread.

The tracking numbers follow reconstructed definitions ([P] Sec. V-B; RECON, ``docs/metrics.md``,
``tracking``). The position differences are read from each job's track, detection and match
tables (:mod:`omnibench.reporting.positions`); a job whose tables are gone gets a note.
"""

from __future__ import annotations

import pandas as pd

from omnibench.errors import OmnibenchError
from omnibench.evaluation.families.tracking import Tracking
from omnibench.evaluation.results import MethodEvaluation, RunEvaluation
from omnibench.reporting import tidy
from omnibench.reporting.content import Section, TableBlock
from omnibench.reporting.figures.tracking import position_difference_distribution, position_difference_over_time
from omnibench.reporting.positions import (
    DETECTION_COLUMNS_USED,
    MATCH_COLUMNS_USED,
    TRACK_COLUMNS_USED,
    position_differences,
    with_labels,
)
from omnibench.reporting.sections.contract import SectionContext, section_of
from omnibench.rundir import EvalJobEntry, RunDirectory, TrackTables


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
    """The position differences of every detector + tracker on every clip, each job's tables read once.

    The detect tables of a job are read once for all the trackers shown on it (its detections are shared), only
    the columns the differences read; the rows come method by method, each method's clips in plan order.
    """
    methods = tidy.tracker_methods(ev)
    read = _TablesOfJobs(run, methods)
    parts = []
    for m in methods:
        for entry in run.eval_jobs():
            if entry.detector != m.detector or m.tracker not in entry.trackers:
                continue
            try:
                (w, _), periodic = run.image_size(entry)
                tables = read(entry, m.tracker)
                diffs = position_differences(tables.tracks[m.tracker], tables.detections,
                                             run.matches(entry, m.tracker, columns=list(MATCH_COLUMNS_USED)),
                                             float(w) if periodic else None)
            except OmnibenchError as exc:
                notes.append(f"position differences of {m.label} on {entry.clip_id} not shown: {exc.where}: {exc.what}")
                continue
            parts.append(with_labels(diffs, m.detector, m.tracker, entry.clip_id))
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


class _TablesOfJobs:
    """A job's detections with the tracks of every tracker shown on it, read at its first use (the columns of
    :func:`~omnibench.reporting.positions.position_differences` alone).

    When they cannot be read together (one tracker's table is gone), each tracker's are read alone, so that the
    error names that tracker's and the others are still shown.
    """

    def __init__(self, run: RunDirectory, methods: list[MethodEvaluation]) -> None:
        self._run = run
        self._methods = methods
        self._read: dict[str, TrackTables | None] = {}

    def __call__(self, entry: EvalJobEntry, tracker: str) -> TrackTables:
        if entry.job_id not in self._read:
            shown = list(dict.fromkeys(m.tracker for m in self._methods
                                       if m.detector == entry.detector and m.tracker is not None
                                       and m.tracker in entry.trackers))
            try:
                self._read[entry.job_id] = self._tables(entry, shown)  # detections and tracks in one read
            except OmnibenchError:
                self._read[entry.job_id] = None
        tables = self._read[entry.job_id]
        return tables if tables is not None else self._tables(entry, [tracker])

    def _tables(self, entry: EvalJobEntry, trackers: list[str]) -> TrackTables:
        return self._run.track_tables(entry, trackers, list(DETECTION_COLUMNS_USED), list(TRACK_COLUMNS_USED))
