"""Comparison of runs: what changed in the config, then the changes beyond chance, then the rest; overlaid curves.

Every run is read from its stored ``metrics.json`` and job evaluations (nothing is re-run); when
every run has sweep points, their Pareto fronts are overlaid and their rates at [P]'s FP rates
tabled. The first run is the baseline. A comparison opens with the config diff of every other
run against it (:mod:`omnibench.reporting.config_diff`), then lists the metrics whose change lies
outside the *paired* bootstrap interval of the difference (the same clips and units resampled
for both runs: :mod:`omnibench.reporting.paired_changes`), largest first, and then the other
changes (inside their interval, or without one: tracking, localisation, counts), largest
first too (:mod:`omnibench.reporting.change_text` for the sizes and units). Metrics neither run
has are left out. The compared metrics are those the metric families declare. Timing is listed
apart and never flagged: it depends on the machine and its load, not on the method.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from omnibench import storage
from omnibench.errors import OmnibenchError
from omnibench.evaluation.results import RunEvaluation, metric_table
from omnibench.reporting import tidy
from omnibench.reporting.change_text import change_size, change_text, interval_text, value_text
from omnibench.reporting.config_diff import ConfigChange, config_diff
from omnibench.reporting.content import TableBlock
from omnibench.reporting.figures.common import RenderedFigure, class_order, error_bars, panel_grid, render
from omnibench.reporting.figures.operating_curves import operating_curve_figure
from omnibench.reporting.paired_changes import paired_intervals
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
        One row per method x metric that some run has: ``method``, ``metric``, then per run
        ``<label>`` (value) and ``<label> CI`` (interval text), and for every run after the first
        ``delta <label>``, ``paired low <label>`` and ``paired high <label>`` (the paired interval
        of the delta, NaN without one), ``significant <label>`` (that interval excludes zero),
        ``changed <label>`` and ``size <label>`` (:func:`omnibench.reporting.change_text.change_size`).
    timing : DataFrame
        Mean and median ms/frame per method and run (never flagged).
    figures : list of RenderedFigure
        Overlaid detection-rate curves and, when every run has sweep points, their (FP rate, DR) fronts.
    fronts : DataFrame
        When every run has sweep points: per run and method, the detection rate at [P] Table 1's FP
        rates read off its front (``run``, ``method``, one column per level); empty otherwise.
    config_changes : dict
        Label of every run after the first -> the parameters its config sets otherwise than the baseline's.
    notes : list of str
        What could not be paired, and why.
    """

    runs: list[str]
    metrics: pd.DataFrame
    timing: pd.DataFrame
    figures: list[RenderedFigure]
    fronts: pd.DataFrame = field(default_factory=pd.DataFrame)
    config_changes: dict[str, list[ConfigChange]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def _any(self, prefix: str, label: str | None = None) -> pd.Series:
        labels = self.runs[1:] if label is None else [label]
        cols = [f"{prefix} {lab}" for lab in labels if f"{prefix} {lab}" in self.metrics.columns]
        if not cols or self.metrics.empty:
            return pd.Series(False, index=self.metrics.index)
        return self.metrics[cols].astype(bool).any(axis=1)

    def _largest_first(self, rows: pd.DataFrame, label: str | None) -> pd.DataFrame:
        labels = self.runs[1:] if label is None else [label]
        size = rows[[f"size {lab}" for lab in labels]].max(axis=1) if len(rows) else pd.Series(dtype=float)
        return rows.assign(_size=size).sort_values("_size", ascending=False, kind="stable").drop(columns="_size")

    def changed(self, label: str | None = None) -> pd.DataFrame:
        """Rows where a later run (or run ``label``) differs from the baseline, largest change first."""
        return self._largest_first(self.metrics[self._any("changed", label)], label)

    def flagged(self, label: str | None = None) -> pd.DataFrame:
        """Changed rows whose paired interval excludes zero (for any later run, or run ``label``), largest first."""
        return self._largest_first(self.metrics[self._any("significant", label) & self._any("changed", label)], label)

    def rest(self, label: str | None = None) -> pd.DataFrame:
        """Changed rows that are not :meth:`flagged`: inside their paired interval or without one, largest first."""
        keep = self._any("changed", label) & ~self._any("significant", label)
        return self._largest_first(self.metrics[keep], label)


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
    metrics = _without_repeated_pipeline_rows(_side_by_side(long, labels), labels)
    notes: list[str] = []
    for run, label in zip(runs[1:], labels[1:], strict=True):
        changed = metrics[metrics[f"changed {label}"]]
        paired, why = paired_intervals(runs[0], run, zip(changed["method"], changed["metric"], strict=True))
        notes += [f"{label}: {n}" for n in why]
        _add_paired(metrics, label, paired)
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
    changes = {label: config_diff(runs[0].config_mapping, r.config_mapping)
               for r, label in zip(runs[1:], labels[1:], strict=True)}
    return Comparison(labels, metrics, _timing(evaluations, labels), [f for f in figures if f is not None], fronts,
                      changes, notes)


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
    ref = base["value"].to_numpy(float)
    for label, d in zip(labels, indexed, strict=True):
        vals = d.reindex(pd.MultiIndex.from_frame(keys))
        out[label] = vals["value"].to_numpy(float)
        out[f"{label} CI"] = [_interval(lo, hi) for lo, hi in zip(vals["ci_lo"], vals["ci_hi"], strict=True)]
        if label == labels[0]:
            continue
        value = vals["value"].to_numpy(float)
        out[f"delta {label}"] = value - ref
        out[f"paired low {label}"] = np.nan
        out[f"paired high {label}"] = np.nan
        out[f"significant {label}"] = False
        out[f"changed {label}"] = ~_same(value, ref)
        out[f"size {label}"] = [change_size(m, a, b) for m, a, b in zip(keys["metric"], ref, value, strict=True)]
    blank = out[labels].isna().all(axis=1)  # a row no run has a value for says nothing
    return out[~blank].reset_index(drop=True)


def _without_repeated_pipeline_rows(metrics: pd.DataFrame, labels: Sequence[str]) -> pd.DataFrame:
    """Leave out a ``detector+tracker`` row whose values equal its detector's row of the same metric in every run.

    A pipeline's detection and false-positive rows are its detector's detections (``docs/metrics.md``): listed
    once, under the detector, so that a change is not counted and shown twice.
    """
    if metrics.empty:
        return metrics
    by_key = {(m, k): i for i, (m, k) in enumerate(zip(metrics["method"], metrics["metric"], strict=True))}
    values = metrics[list(labels)].to_numpy(float)
    drop = []
    for i, (method, metric) in enumerate(zip(metrics["method"], metrics["metric"], strict=True)):
        detector, plus, _ = str(method).partition("+")
        j = by_key.get((detector, metric)) if plus else None
        if j is not None and bool(np.all(_same(values[i], values[j]))):
            drop.append(i)
    return metrics.drop(index=metrics.index[drop]).reset_index(drop=True)


def _add_paired(metrics: pd.DataFrame, label: str, paired: dict[tuple[str, str], Any]) -> None:
    """Fill the paired-interval columns of run ``label`` in place."""
    for i, (method, metric) in enumerate(zip(metrics["method"], metrics["metric"], strict=True)):
        found = paired.get((method, metric))
        if found is None:
            continue
        metrics.loc[i, f"paired low {label}"] = found.low
        metrics.loc[i, f"paired high {label}"] = found.high
        metrics.loc[i, f"significant {label}"] = bool(found.excludes_zero)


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
    # every panel spans all the bins (a class seen in one bin only would otherwise get a span of a fraction of a metre)
    x_range = (float(dr["bin_lo_m"].min()) - 1.0, float(dr["bin_hi_m"].max()) + 1.0 + 0.25 * (len(labels) - 1))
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
        ax.set_xlim(*x_range)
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


#: Rows of the console summary's list of changes outside their paired interval, per run.
CONSOLE_ROWS = 25


def change_rows(comparison: Comparison, rows: pd.DataFrame) -> pd.DataFrame:
    """Display rows: method, metric, the baseline's value, then per later run its value, change and paired interval."""
    base = comparison.runs[0]
    out = pd.DataFrame({"method": rows["method"], "metric": rows["metric"],
                        base: [value_text(m, v) for m, v in zip(rows["metric"], rows[base], strict=True)]})
    for label in comparison.runs[1:]:
        metric, ref, value = rows["metric"], rows[base], rows[label]
        out[label] = [value_text(m, v) for m, v in zip(metric, value, strict=True)]
        out[f"change {label.split(':')[0]}"] = [change_text(m, a, b) for m, a, b in zip(metric, ref, value, strict=True)]
        out[f"paired 95 % interval {label.split(':')[0]}"] = [
            interval_text(m, lo, hi) for m, lo, hi in zip(metric, rows[f"paired low {label}"],
                                                         rows[f"paired high {label}"], strict=True)]
    return out.reset_index(drop=True)


def config_rows(comparison: Comparison) -> pd.DataFrame:
    """One row per differing config parameter of every later run: run, parameter, baseline value, run value."""
    rows = [{"run": label, "parameter": c.key, "baseline": c.old, "this run": c.new}
            for label, changes in comparison.config_changes.items() for c in changes]
    return pd.DataFrame(rows, columns=["run", "parameter", "baseline", "this run"])


def comparison_tables(comparison: Comparison) -> list[TableBlock]:
    """The tables of a comparison: config diff, changes outside the paired interval, the rest (collapsed), timing."""
    flagged, rest = comparison.flagged(), comparison.rest()
    n_changes = sum(len(v) for v in comparison.config_changes.values())
    config_note = ("The configs are the same." if not n_changes else
                   "Keys by their path in the config (lists by position); (not set): the default applies.")
    note = (f"{len(comparison.changed())} of {len(comparison.metrics)} metrics differ from the baseline "
            f"{comparison.runs[0]}; {len(flagged)} of them lie outside the paired 95 % bootstrap interval of the "
            "difference (the clips and units both runs scored, resampled alike for both; docs/metrics.md, Paired "
            "intervals), largest first. Rates in percent, their changes in percentage points (pp).")
    note += "".join(f" {n}." for n in comparison.notes)
    tables = [
        TableBlock("config-table", "What the configs set differently", config_rows(comparison), config_note),
        TableBlock("significant-table", f"Changes outside their paired interval ({len(flagged)})",
                   change_rows(comparison, flagged), note),
        TableBlock("other-changes-table", f"Other changes: inside their paired interval or without one ({len(rest)})",
                   change_rows(comparison, rest),
                   "Sorted by size: rates by their change in points, other metrics by their relative change.",
                   collapsed=True),
        TableBlock("metrics-table", f"All compared metrics ({len(comparison.metrics)})",
                   _display(comparison.metrics), collapsed=True),
        TableBlock("timing-table", "Time per frame (machine-dependent, never flagged)", comparison.timing),
    ]
    if not comparison.fronts.empty:
        tables.append(TableBlock("fronts-table", "Detection rate at [P] Table 1's FP rates, each run's fronts",
                                 comparison.fronts, "Read off each method's (FP rate, DR) Pareto front by linear "
                                 "interpolation (docs/sweeps.md); not reached outside the front's FP range."))
    return tables


def console_lines(comparison: Comparison, path: Path) -> list[str]:
    """The console summary: per later run its config diff, then its changes outside the paired interval, then a count.

    The count line and the rows listed agree: every change outside its interval is listed (up to
    :data:`CONSOLE_ROWS`, then how many more are in ``path``), the others only counted.
    """
    base = comparison.runs[0]
    lines = [f"{path}: {len(comparison.changed())} of {len(comparison.metrics)} metrics changed, "
             f"{len(comparison.flagged())} outside the paired 95 % interval of the difference"]
    for label in comparison.runs[1:]:
        changes = comparison.config_changes.get(label, [])
        lines.append(f"{label} against {base}: config: "
                     + (f"{len(changes)} parameter(s) differ" if changes else "the same"))
        lines += [f"  {c.text()}" for c in changes]
        flagged, rest = comparison.flagged(label), comparison.rest(label)
        lines.append(f"{len(flagged)} change(s) outside the paired 95 % interval, largest first:" if len(flagged)
                     else "no change outside the paired 95 % interval")
        for _, row in flagged.head(CONSOLE_ROWS).iterrows():
            metric = str(row["metric"])
            interval = interval_text(metric, row[f"paired low {label}"], row[f"paired high {label}"])
            lines.append(f"  {row['method']}: {metric}: {value_text(metric, row[base])} -> "
                         f"{value_text(metric, row[label])} ({change_text(metric, row[base], row[label])}; "
                         f"interval {interval})")
        if len(flagged) > CONSOLE_ROWS:
            lines.append(f"  ... {len(flagged) - CONSOLE_ROWS} more in {path}")
        lines.append(f"{len(rest)} other change(s) inside their paired interval or without one: in {path}")
    lines += [f"note: {n}" for n in comparison.notes]
    return lines


def _display(df: pd.DataFrame) -> pd.DataFrame:
    out = df.drop(columns=[c for c in df.columns if c.startswith(("size ", "paired low ", "paired high "))])
    for c in out.columns:
        if c.startswith(("significant ", "changed ")):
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

