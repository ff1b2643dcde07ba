"""The table ``omnibench run`` prints at the end: headline numbers per method, failures, the phase split, the report
path."""

from __future__ import annotations

import math

from rich.console import Console
from rich.markup import escape
from rich.table import Column, Table

from omnibench.evaluation.detection_rate import unit_name
from omnibench.evaluation.intervals import rate_text
from omnibench.evaluation.timing import TOTAL
from omnibench.paper.quantities import run_sample, sample_text
from omnibench.runner.phases import phase_line
from omnibench.runner.run import RunOutcome


def _pct(x: float | None) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:.1f} %"


def _num(x: float | None, fmt: str = "{:.2f}") -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else fmt.format(x)


def headline_rows(metrics) -> list[list[str]]:
    """One row per method of the console table.

    Detection rate of moving objects (all classes and distances, frame level; ``-`` when the
    clips carry no motion state) and of all objects (with its CI, or with its number of
    objects when too few give none), false-positive rate, CDnet pixel F-measure,
    ms/frame, and MOTA / IDF1 / HOTA for trackers. ms/frame is
    the median of the ``total`` stage (the per-frame sum of all stages, ``docs/metrics.md``,
    ``timing.stages.total.median_ms`` of ``metrics.json``); a sum of the stage medians
    would count every stage twice, since ``total`` is one of them.
    """
    rows = []
    for label, m in metrics.methods.items():
        cell = m.detection_rate.get("all", {}).get("all")
        dr = "-" if cell is None else rate_text(cell.frame.rate, cell.frame.low, cell.frame.high, cell.frame.units,
                                                unit_name(cell.frame))
        moving = ((m.sections.get("motion_detection_rate") or {}).get("moving") or {}).get("all", {}).get("all")
        dr_moving = "-" if moving is None or not moving.frame.total else _pct(moving.frame.rate)
        fp = "-" if m.false_positives is None else _pct(m.false_positives.fp_rate)
        total = m.timing.stages.get(TOTAL)
        ms = float("nan") if total is None else total.median_ms
        tr = m.tracking
        mota = "-" if tr is None else _num(tr.clear.get("mota"), "{:.3f}")
        idf1 = "-" if tr is None else _num(tr.clear.get("idf1"), "{:.3f}")
        hota = "-" if tr is None else _num(tr.hota.get("hota"), "{:.3f}")
        f1 = "-" if m.pixel is None else _num(m.pixel.mean.f_measure, "{:.3f}")
        rows.append([label, dr_moving, dr, fp, f1, _num(ms, "{:.1f}"), mota, idf1, hota])
    return rows


def scope_lines(metrics) -> list[str]:
    """One line per tracker method whose MOTA / IDF1 / HOTA score annotated objects only (``tracking_scope``)."""
    out = []
    for label, m in metrics.methods.items():
        tr = m.tracking
        if tr is not None and tr.tracking_scope != "all":
            out.append(f"{label}: MOTA, IDF1, HOTA on annotated objects only ({', '.join(tr.annotated_only_clips)}: "
                       f"annotation not exhaustive; {tr.dropped_predictions} track boxes elsewhere left out)")
    return out


def print_claims(claims, console: Console) -> None:
    """The claims of [P] as a table; one line when none is testable (a sweep runs its entries under point labels)."""
    if not claims:
        return
    if all(c.verdict == "not_testable" for c in claims):
        console.print(f"claims of [P]: none of the {len(claims)} is testable in this run ({claims[0].reason}; "
                      "details: the report's first table)", highlight=False, markup=False)
        return
    robust = any(c.readings for c in claims)
    table = Table("claim", "verdict", *(["robustness"] if robust else []), "why",
                  title="claims of [P] (details: the report's first table)")
    for c in claims:
        table.add_row(c.id, c.verdict, *([c.robustness_text()] if robust else []), c.reason)
    console.print(table)


def print_summary(outcome: RunOutcome, console: Console | None = None) -> None:
    """Print the headline table, any failures, and where the run and its report are."""
    console = console or Console(width=max(120, Console().width))
    if outcome.metrics is not None:
        table = Table(Column("method", overflow="fold"), "DR moving", "detection rate, all (95 % CI)", "FP rate",
                      "pixel F", "ms/frame", "MOTA", "IDF1", "HOTA",
                      title="headline numbers (all classes and distances, frame level)")  # a long label folds whole
        for row in headline_rows(outcome.metrics):
            table.add_row(*(escape(cell) for cell in row))  # sweep labels hold [...]
        console.print(table)
        for line in scope_lines(outcome.metrics):
            console.print(line, highlight=False, markup=False)
        sample = sample_text(run_sample(outcome.metrics))
        if sample:
            console.print(f"sample behind the claims: {sample}", highlight=False, markup=False)
        print_claims(outcome.metrics.claims, console)
    for f in outcome.failures:
        console.print(f"[red]failed[/red]: clip {escape(f.clip)}, {escape(f.component)}: {escape(f.error)}",
                      highlight=False)
    console.print(f"jobs: {outcome.computed} computed, {outcome.reused} reused from the cache", highlight=False)
    phases = phase_line(outcome.phases)
    if phases is not None:
        console.print(phases, highlight=False, markup=False)
    console.print(f"run directory: {outcome.run_dir}", highlight=False)
    if outcome.report is not None:
        console.print(f"report: {outcome.report}", highlight=False)
