"""The report's [S2] section: the classifier table, the four track-success tables and [S2]'s claims (``docs/s2.md``).

Shown for a run with an ``s2:`` section (its ``s2.json``, :mod:`omnibench.runner.s2`): [S2] Sec. IV-A's
classifier accuracy beside the measured test confusion, [S2] Sec. IV-B's four tables (success, fail,
total and percentage per clip and summed) beside [S2]'s own, and the verdict of each of [S2]'s claims.
"""

from __future__ import annotations

import math
from typing import Any

import pandas as pd

from omnibench.paper.s2 import PAPER_CLASSIFIER, PAPER_TRACKS
from omnibench.reporting.content import Section, TableBlock
from omnibench.reporting.sections.contract import RunSection, SectionContext, section_of
from omnibench.runner.s2 import read_s2


def _pct(value: float | None) -> str:
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{100 * value:.2f}"


def _interval(m: dict[str, Any]) -> str:
    low, high = m.get("low"), m.get("high")
    text = f"{100 * m['value']:.1f} %"
    if low is None or high is None or math.isnan(low) or math.isnan(high):
        return text
    return f"{text} [{100 * low:.1f}, {100 * high:.1f}]"


def classifier_frames(data: dict[str, Any]) -> tuple[pd.DataFrame, pd.DataFrame] | None:
    """The accuracy table (measured beside [S2] Sec. IV-A) and the per-class confusion; None without a classifier."""
    rates, counts = data.get("classifier_rates") or {}, data.get("classifier")
    if not rates or counts is None:
        return None
    keys = ("true_positive", "true_negative", "average")
    accuracy = pd.DataFrame({
        "": ["measured (95 % interval)", "[S2] Sec. IV-A"],
        **{k.replace("_", " ").title(): [_interval(rates[k]), f"{100 * PAPER_CLASSIFIER[k]:.1f} %"] for k in keys}})
    confusion = pd.DataFrame({
        "class (ground truth)": ["vehicle", "non-vehicle"],
        "classified vehicle": [counts["kept_vehicles"], counts["others"] - counts["dropped_others"]],
        "classified non-vehicle": [counts["vehicles"] - counts["kept_vehicles"], counts["dropped_others"]],
        "test detections": [counts["vehicles"], counts["others"]],
        "training detections": [counts["train_vehicles"], counts["train_others"]]})
    return accuracy, confusion


def track_frame(cell: dict[str, Any]) -> pd.DataFrame:
    """One of [S2]'s four tables: success / fail / total / percentage per clip and summed, [S2]'s beside."""
    clips = cell["clips"]
    success = [c["success"] for c in clips]
    total = [c["total"] for c in clips]
    paper = PAPER_TRACKS[(cell["camera"], bool(cell["classifier"]))]
    s_sum, t_sum = sum(success), sum(total)
    p_s, p_t = sum(p[0] for p in paper), sum(p[1] for p in paper)
    frame = pd.DataFrame({"": ["success", "fail", "total", "percentage"]})
    for c, s, t in zip(clips, success, total, strict=True):
        frame[c["clip_id"]] = [str(s), str(t - s), str(t), _pct(s / t if t else None)]
    frame["summary"] = [str(s_sum), str(t_sum - s_sum), str(t_sum), _pct(s_sum / t_sum if t_sum else None)]
    frame["[S2] summary"] = [str(p_s), str(p_t - p_s), str(p_t), _pct(p_s / p_t)]
    return frame


def claims_frame(data: dict[str, Any]) -> pd.DataFrame:
    """One row per claim of [S2]: source, claim, verdict, reason."""
    return pd.DataFrame([{"source": c["source"], "claim": c["claim"], "verdict": c["verdict"], "reason": c["reason"]}
                         for c in data["claims"]])


@section_of(RunSection.S2, order=35)
def s2_section(ctx: SectionContext) -> Section | None:
    """The [S2] section; None for a run without an ``s2:`` section."""
    data = read_s2(ctx.run.path)
    if data is None:
        return None
    section = Section("s2", "[S2]: classifier and track success (still and moving camera)",
                      intro="[S2] Sec. IV reproduced on synthetic clips (docs/s2.md: the track-success "
                            "reconstruction, the classifier's features and training, the moving camera).")
    section.tables.append(TableBlock("s2-claims", "[S2]'s claims", claims_frame(data)))
    frames = classifier_frames(data)
    if frames is not None:
        section.tables.append(TableBlock("s2-classifier", "Performance of the classifier ([S2] Sec. IV-A)", frames[0]))
        section.tables.append(TableBlock("s2-confusion", "Classifier confusion on the test clips", frames[1]))
    for cell in data["cells"]:
        title = (f"Track {'with' if cell['classifier'] else 'without'} classifier using "
                 f"{'stationary' if cell['camera'] == 'still' else 'moving'} camera")
        section.tables.append(TableBlock(f"s2-tracks-{cell['camera']}-{'with' if cell['classifier'] else 'without'}",
                                         title, track_frame(cell)))
    return section
