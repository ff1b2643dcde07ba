"""Side-by-side comparison of runs: metrics with deltas, deltas outside the intervals, overlaid curves.

Every run is read from its stored ``metrics.json`` (nothing is recomputed); when every run has
sweep points, their Pareto fronts are overlaid and their rates at [P]'s FP rates tabled. The first
run is the baseline: for every other run and every metric the table gives the value,
the delta to the baseline, and whether the run's value lies outside the baseline's
confidence interval (detection rates: the evaluation's bootstrap interval; FP rate:
the FP-rate interval of :func:`omnibench.evaluation.families.false_positives.fp_interval`).
The compared metrics are those the metric families declare. Metrics without an interval are
marked changed or unchanged only. Timing is listed apart and never flagged: it depends
on the machine and its load, not on the method.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from omnibench import storage
from omnibench.errors import OmnibenchError
from omnibench.evaluation.results import RunEvaluation, metric_table
from omnibench.reporting import tidy
from omnibench.reporting.content import TableBlock
from omnibench.reporting.figures.common import RenderedFigure, class_order, error_bars, panel_grid, render
from omnibench.reporting.figures.operating_curves import operating_curve_figure
from omnibench.reporting.reference import load_paper_reference
from omnibench.reporting.sections.operating_curves import levels_table, paper_levels, sweep_styles
from omnibench.reporting.style import MethodStyles
from omnibench.rundir import RunDirectory
from omnibench.sweeps.operating_points import rates_at_levels
from omnibench.sweeps.results import sweep_results

#: Relative tolerance under which two values count as equal (float round-off only).
EQUAL_RTOL = 1e-9
_RUN_LINESTYLES = ("-", "--", ":", "-.", (0, (5, 1)), (0, (1, 1)))
_RUN_MARKERS = ("o", "s", "^", "D", "v", "P")


@dataclass
class Comparison:
    """The comparison of a baseline run with one or more others.

    Parameters
    ----------
    runs : list of str
        Run labels (``A: <directory name>`` ...), baseline first.
    metrics : DataFrame
        One row per method x metric: ``method``, ``metric``, then per run ``<label>``
        (value), ``<label> CI`` (interval text), and for every run after the first
        ``delta <label>``, ``outside CI <label>`` and ``changed <label>``.
    timing : DataFrame
        Mean and median ms/frame per method and run (never flagged).
    figures : list of RenderedFigure
        Overlaid detection-rate curves and, when every run has sweep points, their (FP rate, DR) fronts.
    fronts : DataFrame
        When every run has sweep points: per run and method, the detection rate at [P] Table 1's FP
        rates read off its front (``run``, ``method``, one column per level); empty otherwise.
    """

    runs: list[str]
    metrics: pd.DataFrame
    timing: pd.DataFrame
    figures: list[RenderedFigure]
    fronts: pd.DataFrame = field(default_factory=pd.DataFrame)

    def changed(self) -> pd.DataFrame:
        """Rows where any later run differs from the baseline."""
        cols = [c for c in self.metrics.columns if c.startswith("changed ")]
        if not cols or self.metrics.empty:
            return self.metrics.iloc[0:0]
        return self.metrics[self.metrics[cols].any(axis=1)]

    def flagged(self) -> pd.DataFrame:
        """Rows where any later run lies outside the baseline's interval."""
        cols = [c for c in self.metrics.columns if c.startswith("outside CI ")]
        if not cols or self.metrics.empty:
            return self.metrics.iloc[0:0]
        return self.metrics[self.metrics[cols].any(axis=1)]


def compare_runs(run_dirs: Sequence[str | Path]) -> Comparison:
    """Compare runs (the first is the baseline) from their stored metrics.

    Raises
    ------
    OmnibenchError
        Fewer than two runs, or a directory that is not a finished run.
    """
    if len(run_dirs) < 2:
        raise OmnibenchError("compare", "give at least two run directories")
    runs = [RunDirectory(p) for p in run_dirs]
    labels = [f"{chr(ord('A') + i) if i < 26 else i}: {r.path.name}" for i, r in enumerate(runs)]
    evaluations = [r.evaluation for r in runs]
    long = [metric_values(ev) for ev in evaluations]
    metrics = _side_by_side(long, labels)
    components: dict[str, str] = {}
    for r in runs:
        for label, name in r.detector_components().items():
            components.setdefault(label, name)
    for ev in evaluations:
        for m in ev.methods.values():
            components.setdefault(m.detector, m.detector)
    styles = MethodStyles(list(components.items()))
    figures = [overlaid_detection_rates(evaluations, labels, styles)]
    fronts_figure, fronts = overlaid_fronts(runs, labels)
    figures.append(fronts_figure)
    return Comparison(labels, metrics, _timing(evaluations, labels), [f for f in figures if f is not None], fronts)


def overlaid_fronts(runs: list[RunDirectory], labels: list[str]) -> tuple[RenderedFigure | None, pd.DataFrame]:
    """The (FP rate, DR) fronts of every run in one figure and the rates at [P]'s FP rates; none unless all sweep.

    The sweep tables are read from the runs (built in memory where a run has none stored; the
    run directories are not written).
    """
    tables = [sweep_results(r.path, write_missing=False) for r in runs]
    if any(t is None for t in tables):
        return None, pd.DataFrame()
    paper = load_paper_reference()
    levels = paper_levels(paper)
    combined = pd.concat([t.assign(run=label) for t, label in zip(tables, labels, strict=True)], ignore_index=True)
    figure = operating_curve_figure(combined, sweep_styles(combined), "fp", references=levels, run_labels=labels)
    parts = [levels_table(rates_at_levels(t, levels)).assign(run=label)
             for t, label in zip(tables, labels, strict=True)]
    fronts = pd.concat(parts, ignore_index=True)
    return figure, fronts[["run", *[c for c in fronts.columns if c != "run"]]]


def metric_values(ev: RunEvaluation) -> pd.DataFrame:
    """``method, metric, value, ci_lo, ci_hi`` of the compared metrics of one run (also the gate's metrics).

    The metrics are those the metric families declare (:func:`omnibench.evaluation.results.metric_table`);
    metrics withheld on the run's clips are left out (the gate reads them from ``metric_table``).
    """
    table = metric_table(ev)
    return table.loc[table["withheld"] == "", ["method", "metric", "value", "ci_lo", "ci_hi"]]


def _side_by_side(long: list[pd.DataFrame], labels: list[str]) -> pd.DataFrame:
    keys = pd.concat([d[["method", "metric"]] for d in long]).drop_duplicates().reset_index(drop=True)
    out = keys.copy()
    indexed = [d.set_index(["method", "metric"]) for d in long]
    base = indexed[0].reindex(pd.MultiIndex.from_frame(keys))
    for label, d in zip(labels, indexed, strict=True):
        vals = d.reindex(pd.MultiIndex.from_frame(keys))
        out[label] = vals["value"].to_numpy(float)
        out[f"{label} CI"] = [_interval(lo, hi) for lo, hi in zip(vals["ci_lo"], vals["ci_hi"], strict=True)]
        if label == labels[0]:
            continue
        value, ref = vals["value"].to_numpy(float), base["value"].to_numpy(float)
        lo, hi = base["ci_lo"].to_numpy(float), base["ci_hi"].to_numpy(float)
        out[f"delta {label}"] = value - ref
        with np.errstate(invalid="ignore"):
            outside = np.isfinite(lo) & np.isfinite(hi) & np.isfinite(value) & ((value < lo) | (value > hi))
        out[f"outside CI {label}"] = outside
        out[f"changed {label}"] = ~_same(value, ref)
    return out


def _same(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    both_nan = np.isnan(a) & np.isnan(b)
    with np.errstate(invalid="ignore"):
        close = np.isclose(a, b, rtol=EQUAL_RTOL, atol=0.0)
    return both_nan | close


def _interval(lo: float, hi: float) -> str:
    return f"[{lo:.4g}, {hi:.4g}]" if math.isfinite(lo) and math.isfinite(hi) else ""


def _timing(evaluations: list[RunEvaluation], labels: list[str]) -> pd.DataFrame:
    rows = []
    for label, ev in zip(labels, evaluations, strict=True):
        for m in ev.methods.values():
            total = m.timing.stages.get(tidy.TOTAL_STAGE)
            if total is not None:
                rows.append({"run": label, "method": m.label, "mean ms/frame": total.mean_ms,
                             "median ms/frame": total.median_ms, "CPU": m.timing.cpu})
    return pd.DataFrame(rows)


def overlaid_detection_rates(evaluations: list[RunEvaluation], labels: list[str],
                             styles: MethodStyles) -> RenderedFigure | None:
    """Detection rate vs distance of every run overlaid: one panel per class, colour by method, line by run."""
    tables = [tidy.detection_rate_table(ev).assign(run=label) for ev, label in zip(evaluations, labels, strict=True)]
    dr = pd.concat(tables, ignore_index=True)
    if dr.empty:
        return None
    classes = class_order(dr["cls"])
    fig, axes = panel_grid(len(classes))
    methods = styles.ordered(list(dict.fromkeys(dr["method"])))
    for ax, cls in zip(axes, classes, strict=False):
        for method in methods:
            for k, label in enumerate(labels):
                part = dr[(dr["cls"] == cls) & (dr["method"] == method) & (dr["run"] == label)].sort_values("bin_lo_m")
                if part.empty:
                    continue
                x = (part["bin_lo_m"] + part["bin_hi_m"]) / 2 + 0.25 * k
                yerr = error_bars(part["rate"], part["ci_lo"], part["ci_hi"])
                colour = styles[method].colour
                ax.errorbar(x, part["rate"], yerr=yerr, capsize=2, color=colour,
                            linestyle=_RUN_LINESTYLES[k % len(_RUN_LINESTYLES)],
                            marker=_RUN_MARKERS[k % len(_RUN_MARKERS)], markerfacecolor="white",
                            markeredgecolor=colour, label=f"{method} [{label.split(':')[0]}]")
        ax.set_title(cls)
        ax.set_ylim(0, 1.05)
        ax.set_xlabel("distance from camera (m)")
        ax.set_ylabel("detection rate")
        ax.grid(True, color="#dddddd", linewidth=0.6)
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncol=min(len(names), 4), fontsize=8, bbox_to_anchor=(0.5, -0.04))
    fig.suptitle("Detection rate by distance, runs overlaid")
    fig.tight_layout(rect=(0, 0.08, 1, 0.96))
    runs = "; ".join(labels)
    return render(fig, "compare_detection_rate", "Detection rate vs distance, runs overlaid",
                  f"Colour: method; line style and marker: run ({runs}); bars: confidence intervals.")


def comparison_tables(comparison: Comparison) -> list[TableBlock]:
    """The tables of a comparison report: changed metrics, all metrics, timing."""
    changed = comparison.changed()
    note = ("No metric differs between the runs." if changed.empty else
            f"{len(changed)} metric(s) differ from the baseline {comparison.runs[0]}; "
            f"{len(comparison.flagged())} lie outside the baseline's confidence interval.")
    tables = [
        TableBlock("changed-table", "Changed metrics (delta = run - baseline)", _display(changed), note),
        TableBlock("metrics-table", "All compared metrics", _display(comparison.metrics)),
        TableBlock("timing-table", "Time per frame (machine-dependent, never flagged)", comparison.timing),
    ]
    if not comparison.fronts.empty:
        tables.append(TableBlock("fronts-table", "Detection rate at [P] Table 1's FP rates, each run's fronts",
                                 comparison.fronts, "Read off each method's (FP rate, DR) Pareto front by linear "
                                 "interpolation (docs/sweeps.md); not reached outside the front's FP range."))
    return tables


def _display(df: pd.DataFrame) -> pd.DataFrame:
    out = df.copy()
    for c in out.columns:
        if c.startswith(("outside CI ", "changed ")):
            out[c] = np.where(out[c].astype(bool), "yes", "")
    return out


def write_comparison(comparison: Comparison, out: str | Path, fmt: str = "html") -> Path:
    """Write the comparison as one self-contained HTML page or as Markdown."""
    from omnibench.reporting.html_page import comparison_page
    from omnibench.reporting.markdown import comparison_markdown

    if fmt not in ("html", "md"):
        raise OmnibenchError("--format", f"unknown format {fmt!r} (html or md)")
    tables = comparison_tables(comparison)
    if fmt == "html":
        text = comparison_page(comparison.runs, tables, comparison.figures)
    else:
        text = comparison_markdown(comparison.runs, tables)
    return storage.write_text(out, text)

