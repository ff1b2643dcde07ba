"""The report's detection-rate section ([P] Figs. 16 and 19): figures per method and level, the rate per bin.

Bins and rate definition are reconstructions ([P] Sec. V-B; RECON, ``docs/metrics.md``,
``detection_rate[class][bin]``). :func:`no_rate_within` says why the headline has no rate
within [P]'s range.
"""

from __future__ import annotations

import math
from typing import Any

import pandas as pd

from omnibench.evaluation.bins import DistanceBin
from omnibench.evaluation.detection_rate import ALL, UNKNOWN
from omnibench.evaluation.families.detection_rate import DetectionRate, cell_at
from omnibench.evaluation.results import MethodEvaluation
from omnibench.reporting import tidy
from omnibench.reporting.content import Link, Section, TableBlock
from omnibench.reporting.figures.common import RenderedFigure, class_order
from omnibench.reporting.figures.detection_rate import detection_rate_all_methods, detection_rate_one_method
from omnibench.reporting.sections.contract import SectionContext, section_of
from omnibench.reporting.style import MethodStyles


@section_of(DetectionRate, order=10)
def detection_rate_section(ctx: SectionContext) -> Section:
    """Rate vs distance of the primary detector and of all detectors (frame and object level), the rate table."""
    ev, styles, paper, primary = ctx.evaluation, ctx.styles, ctx.paper, ctx.primary
    section = Section("detection-rate", "Detection rate by distance ([P] Figs. 16 and 19)")
    dr = tidy.detection_rate_table(ev, "frame")
    if dr.empty or dr["n"].sum() == 0:
        section.intro = "No ground truth with a known distance: detection rate by distance cannot be shown."
        return section
    edges = ev.settings.distance_bins_m
    section.links.append(Link("#failure-cases", "Failure cases: which objects each detector missed and which "
                                                "detections were false, by class and distance"))
    obj = tidy.detection_rate_table(ev, "object")
    with_object = not obj.empty and obj["n"].sum() > 0
    figures = 1 + (primary in set(dr["method"])) + with_object
    if primary in set(dr["method"]):
        ctx.step(f"figure 1/{figures}: {primary}")
        section.figures.append(detection_rate_one_method(dr, primary, styles, paper, "instance", edges))
    ctx.step(f"figure {len(section.figures) + 1}/{figures}: all methods, frame level")
    section.figures.append(detection_rate_all_methods(dr, styles, paper, "instance", edges))
    if with_object:
        ctx.step(f"figure {figures}/{figures}: all methods, object level")
        fig = detection_rate_all_methods(obj, styles, paper, "object", edges)
        section.figures.append(_renamed(fig, "detection_rate_all_methods_object", "Detection rate vs distance: all "
                                        "methods, object level"))
    section.tables.append(TableBlock("dr-table", "Detection rate per bin (frame level): rate [CI] (instances)",
                                     _dr_wide(dr, styles)))
    return section


def no_rate_within(method: MethodEvaluation, max_m: float) -> str:
    """Why there is no detection rate within ``max_m``: no distances at all (uncalibrated camera), or none that near."""
    total, unknown = cell_at(method.detection_rate, ALL, ALL), cell_at(method.detection_rate, ALL, UNKNOWN)
    if total is not None and total.frame.total and unknown is not None and unknown.frame.total == total.frame.total:
        return ("distances unknown (no camera calibration: give the clip's manifest a camera block with height_m "
                "and a calibration, docs/formats.md)")
    return f"no ground truth within {max_m:g} m"


def _dr_wide(dr: pd.DataFrame, styles: MethodStyles) -> pd.DataFrame:
    rows = []
    for method in styles.ordered(list(dict.fromkeys(dr["method"]))):
        part = dr[dr["method"] == method]
        for cls in class_order(part["cls"]):
            row: dict[str, Any] = {"method": method, "class": cls}
            for r in part[part["cls"] == cls].sort_values("bin_lo_m").itertuples(index=False):
                label = DistanceBin(r.bin_lo_m, r.bin_hi_m).label
                row[f"{label} m"] = _cell_rate(r.rate, r.ci_lo, r.ci_hi, r.n, r.units, r.unit)
            rows.append(row)
    return pd.DataFrame(rows)


def _cell_rate(rate: float, lo: float, hi: float, n: int, units: int, unit: str) -> str:
    """``rate [lo, hi] (instances)``; without an interval (too few units) its number of units instead."""
    if n == 0 or not math.isfinite(rate):
        return ""
    if math.isfinite(lo) and math.isfinite(hi):
        return f"{rate:.2f} [{lo:.2f}, {hi:.2f}] ({int(n)})"
    return f"{rate:.2f} ({int(n)}; no CI: n = {int(units)} {unit}{'' if units == 1 else 's'})"


def _renamed(fig: RenderedFigure, name: str, title: str) -> RenderedFigure:
    return fig.renamed(name, title)
