"""The report's per-clip section: each clip on its own, for a run of several clips (one condition each).

Every clip is combined on its own by evaluation (``RunEvaluation.by_clip``); this table shows
each detector's headline numbers clip by clip, so a stress condition of ``configs/stress.yaml``
(cloud transits, dense traffic, camera sway, rain, dusk) is read apart from the others and from
the paper-condition reference, and the spread from seed to seed is visible in the main job.
"""

from __future__ import annotations

import math

import pandas as pd

from omnibench.evaluation.detection_rate import RateCI
from omnibench.evaluation.families.detection_rate import cell_at
from omnibench.evaluation.families.motion import state_cells
from omnibench.evaluation.results import MethodEvaluation, RunEvaluation
from omnibench.reporting.content import Section, TableBlock
from omnibench.reporting.sections.contract import RunSection, SectionContext, section_of


def per_clip_frame(ev: RunEvaluation) -> pd.DataFrame:
    """Rows ``clip, method``: moving-object and all-object detection rate, paper and strict FP rate."""
    rows = []
    for clip, methods in ev.by_clip.items():
        for m in methods.values():
            if m.tracker is None:
                rows.append({"clip": clip, "method": m.label, **_numbers(m)})
    return pd.DataFrame(rows)


@section_of(RunSection.PER_CLIP, order=70)
def per_clip_section(ctx: SectionContext) -> Section:
    """The per-clip section; empty for a run of one clip."""
    section = Section("per-clip", "Per clip (per condition)")
    frame = per_clip_frame(ctx.evaluation)
    if frame.empty:
        return section
    section.intro = ("Each clip evaluated on its own (frame-level detection rate, 95 % bootstrap intervals). In "
                     "configs/stress.yaml every clip is one condition.")
    section.tables.append(TableBlock("per-clip-table", "Detection and false positives per clip", frame))
    return section


def _numbers(m: MethodEvaluation) -> dict[str, str]:
    moving = cell_at(state_cells(m.motion_detection_rate, "moving"))
    everything = cell_at(m.detection_rate)
    fp = m.false_positives
    return {
        "detection rate, moving": _rate(moving.frame) if moving is not None else "-",
        "detection rate, all": _rate(everything.frame) if everything is not None else "-",
        "FP rate": _text(fp.fp_rate, fp.fp_rate_low, fp.fp_rate_high) if fp is not None else "-",
        "FP rate (one-to-one)": _text(fp.fp_rate_one_to_one, fp.fp_rate_one_to_one_low,
                                      fp.fp_rate_one_to_one_high) if fp is not None else "-",
    }


def _rate(cell: RateCI) -> str:
    return _text(cell.rate, cell.low, cell.high) if cell.total else "-"


def _text(rate: float, low: float, high: float) -> str:
    if rate is None or math.isnan(rate):
        return "-"
    interval = "" if low is None or high is None or math.isnan(low) or math.isnan(high) else \
        f" [{100 * low:.1f}, {100 * high:.1f}]"
    return f"{100 * rate:.1f} %{interval}"
