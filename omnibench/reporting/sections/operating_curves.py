"""The report's "Operating curves" section: a sweep run's fronts, its rates at [P]'s FP rates, its sensitivities.

Present only in the report of a run with sweep points (``sweep_points.json``, ``docs/sweeps.md``); it
reads the stored sweep table (``sweep.parquet``, written first when missing) and draws
:mod:`omnibench.reporting.figures.operating_curves`. The FP levels are [P] Table 1's, each
named by the paper method it belongs to (``paper_reference.json``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pandas as pd

from omnibench.reporting.content import Section, TableBlock
from omnibench.reporting.figures.operating_curves import operating_curve_figure, sensitivity_figure
from omnibench.reporting.reference import PAPER_METHODS, PaperReference, paper_method_label
from omnibench.reporting.sections.contract import RunSection, SectionContext, section_of
from omnibench.reporting.style import MethodStyles
from omnibench.sweeps.operating_points import AT_POINT, INTERPOLATED, rates_at_levels
from omnibench.sweeps.results import sweep_results
from omnibench.sweeps.sensitivity import sensitivity, swept_parameters
from omnibench.sweeps.table import param_columns

SECTION_ID = "operating-curves"


def paper_levels(paper: PaperReference) -> list[tuple[str, float]]:
    """[P] Table 1's FP rates as ``(name, fraction)``, in the table's order (``Con 1 11.3 %`` ...)."""
    return [(f"{paper_method_label(k)} {paper.fp_rate_percent[k]:g} %", paper.fp_rate_percent[k] / 100)
            for k in PAPER_METHODS if k in paper.fp_rate_percent]


def sweep_styles(table: pd.DataFrame) -> MethodStyles:
    """One style per swept method, the paper's methods in their fixed slots (by component name)."""
    return MethodStyles(list(dict.fromkeys(zip(table["method"], table["component"], strict=True))))


@section_of(RunSection.OPERATING_CURVES, order=30)
def operating_curves_hook(ctx: SectionContext) -> Section | None:
    """The section of a sweep run (:func:`operating_curves_section`); None for any other run."""
    return operating_curves_section(ctx.run.path, ctx.paper)


def operating_curves_section(run_dir: Path, paper: PaperReference) -> Section | None:
    """The section of a sweep run; None for a run without sweep points (its report has no such section)."""
    table = sweep_results(run_dir)
    if table is None:
        return None
    section = Section(SECTION_ID, "Operating curves (parameter sweep)",
                      "Every sweep point of every method in detection rate (frame level, class all, distance bin "
                      "all) against FP rate and time per frame; a method's Pareto front keeps the points no other "
                      "point of it beats in both. Definitions: docs/sweeps.md.")
    styles = sweep_styles(table)
    levels = paper_levels(paper)
    section.figures.append(operating_curve_figure(table, styles, "fp", references=levels))
    section.figures.append(operating_curve_figure(table, styles, "ms"))
    for param in swept_parameters(table):
        section.figures.append(sensitivity_figure(sensitivity(table, param), param, styles))
    section.tables.append(TableBlock(
        "oc-levels-table", "Detection rate at [P] Table 1's FP rates, read off each method's front",
        levels_table(rates_at_levels(table, levels)),
        "Linear interpolation between the two front points that bracket the FP rate; the interval interpolates "
        "their interval bounds (RECON). Outside a front's FP range: not reached (no extrapolation). Best point: "
        "the measured point with the highest detection rate at an FP rate at most the level."))
    section.tables.append(TableBlock("oc-points-table", "Sweep points", points_table(table)))
    return section


def levels_table(rates: pd.DataFrame) -> pd.DataFrame:
    """One row per method, one column per FP level: ``rate [low, high]`` or why there is none, and the best point."""
    rows: dict[str, dict[str, Any]] = {}
    for r in rates.itertuples(index=False):
        row = rows.setdefault(r.method, {"method": r.method})
        row[f"DR at {r.level} FP"] = _level_cell(r)
    return pd.DataFrame(list(rows.values()))


def _level_cell(r: Any) -> str:
    """The interpolated rate (or why there is none), then the best measured point at that FP rate."""
    if r.status in (AT_POINT, INTERPOLATED):
        ci = f" [{r.dr_low:.3f}, {r.dr_high:.3f}]" if math.isfinite(r.dr_low) and math.isfinite(r.dr_high) else ""
        text = f"{r.dr:.3f}{ci} ({r.status})"
    elif math.isfinite(r.fp_min):
        text = f"{r.status} (front FP {100 * r.fp_min:.1f} to {100 * r.fp_max:.1f} %)"
    else:
        text = r.status
    if isinstance(r.best_label, str):
        text += f"; best point {r.best_label}: {r.best_dr:.3f} at {100 * r.best_fp_rate:.1f} % FP"
    return text


def points_table(table: pd.DataFrame) -> pd.DataFrame:
    """The sweep table for display: point, parameters, rates with intervals, time, front membership."""
    out = table[["label", "method", *param_columns(table)]].rename(columns=lambda c: c.removeprefix("param."))
    out["DR [CI]"] = [_with_ci(v, lo, hi) for v, lo, hi in zip(table["dr"], table["dr_low"], table["dr_high"],
                                                                strict=True)]
    out["FP rate [CI] (%)"] = [_with_ci(100 * v, 100 * lo, 100 * hi, ".1f") for v, lo, hi in
                               zip(table["fp_rate"], table["fp_rate_low"], table["fp_rate_high"], strict=True)]
    out["ms/frame"] = table["ms_per_frame"].round(2)
    out["on FP front"] = table["front_fp"].map({True: "yes", False: ""})
    out["on time front"] = table["front_ms"].map({True: "yes", False: ""})
    out["status"] = table["status"]
    return out


def _with_ci(value: float, lo: float, hi: float, fmt: str = ".3f") -> str:
    if not math.isfinite(value):
        return ""
    ci = f" [{lo:{fmt}}, {hi:{fmt}}]" if math.isfinite(lo) and math.isfinite(hi) else ""
    return f"{value:{fmt}}{ci}"
