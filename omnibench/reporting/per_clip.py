"""Per-clip rows of a run with several clips: each condition of ``configs/stress.yaml`` on its own (issue 15 item 1).

Every clip is combined on its own by evaluation (``RunEvaluation.by_clip``); this table shows
each detector's headline numbers clip by clip, so a stress condition (cloud transits, dense
traffic, camera sway, rain, dusk) is read apart from the others and from the paper-condition
reference, and seed-to-seed spread is visible in the main job.
"""

from __future__ import annotations

import math
from typing import Any

import pandas as pd

from omnibench.evaluation.results import MethodEvaluation, RunEvaluation
from omnibench.reporting.content import Section, TableBlock


def per_clip_frame(ev: RunEvaluation) -> pd.DataFrame:
    """Rows ``clip, method``: moving-object and all-object detection rate, paper and strict FP rate."""
    rows = []
    for clip, methods in ev.by_clip.items():
        for m in methods.values():
            if m.tracker is None:
                rows.append({"clip": clip, "method": m.label, **_numbers(m)})
    return pd.DataFrame(rows)


def per_clip_section(ev: RunEvaluation) -> Section:
    """The per-clip section; empty for a run of one clip."""
    section = Section("per-clip", "Per clip (per condition)")
    frame = per_clip_frame(ev)
    if frame.empty:
        return section
    section.intro = ("Each clip evaluated on its own (frame-level detection rate, 95 % bootstrap intervals). In "
                     "configs/stress.yaml every clip is one condition.")
    section.tables.append(TableBlock("per-clip-table", "Detection and false positives per clip", frame))
    return section


def _numbers(m: MethodEvaluation) -> dict[str, Any]:
    motion = m.sections.get("motion_detection_rate") or {}
    moving = ((motion.get("moving") or {}).get("all") or {}).get("all")
    everything = ((m.sections.get("detection_rate") or {}).get("all") or {}).get("all")
    fp = m.sections.get("false_positives")
    return {
        "detection rate, moving": _rate(moving.frame) if moving else "-",
        "detection rate, all": _rate(everything.frame) if everything else "-",
        "FP rate": _text(fp.fp_rate, fp.fp_rate_low, fp.fp_rate_high) if fp else "-",
        "FP rate (one-to-one)": _text(fp.fp_rate_one_to_one, fp.fp_rate_one_to_one_low,
                                      fp.fp_rate_one_to_one_high) if fp else "-",
    }


def _rate(cell: Any) -> str:
    return _text(cell.rate, cell.low, cell.high) if cell.total else "-"


def _text(rate: float, low: float, high: float) -> str:
    if rate is None or math.isnan(rate):
        return "-"
    interval = "" if low is None or high is None or math.isnan(low) or math.isnan(high) else \
        f" [{100 * low:.1f}, {100 * high:.1f}]"
    return f"{100 * rate:.1f} %{interval}"
