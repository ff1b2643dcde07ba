"""Tidy tables from a run's stored evaluation (``metrics.json``), for the figures and tables.

Nothing is recomputed from detections here: every number is read from
:class:`omnibench.evaluation.results.RunEvaluation`; the only derived values are
pooled rates over several distance bins (``sum(hits) / sum(total)``), and, for
``metrics.json`` files written before the FP-rate bootstrap interval existed, a Wilson
interval of the FP rate (approximate: it treats detections as independent).
"""

from __future__ import annotations

import math
import re
from statistics import NormalDist

import numpy as np
import pandas as pd

from omnibench.evaluation.results import MethodEvaluation, RunEvaluation
from omnibench.reporting.figures.detection_rate import DR_COLUMNS
from omnibench.reporting.figures.false_positives import FP_COLUMNS
from omnibench.reporting.figures.timing import TIMING_COLUMNS

_BIN = re.compile(r"^(?P<lo>\d+(?:\.\d+)?)-(?P<hi>\d+(?:\.\d+)?)$")
#: Name of the per-frame total in the timing summaries (not a stage).
TOTAL_STAGE = "total"
#: Confidence level of the Wilson fallback interval of the FP rate.
WILSON_CONFIDENCE = 0.95


def detector_methods(ev: RunEvaluation) -> list[MethodEvaluation]:
    """Detector-only methods (no tracker), in ``metrics.json`` order."""
    return [m for m in ev.methods.values() if m.tracker is None]


def tracker_methods(ev: RunEvaluation) -> list[MethodEvaluation]:
    """Detector + tracker methods, in ``metrics.json`` order."""
    return [m for m in ev.methods.values() if m.tracker is not None]


def bin_edges(label: str) -> tuple[float, float] | None:
    """``(lo, hi)`` of a finite distance bin label ``"5-10"``; None for ``>=35``, ``all``, ``unknown`` ..."""
    match = _BIN.match(label)
    return None if match is None else (float(match["lo"]), float(match["hi"]))


def detection_rate_table(ev: RunEvaluation, level: str = "frame") -> pd.DataFrame:
    """Detection rate per detector, class and finite distance bin (columns :data:`DR_COLUMNS`).

    Parameters
    ----------
    ev : RunEvaluation
        The run's evaluation.
    level : {"frame", "object"}
        Instance-level or object-level rates (spec §7.1, register item 12, RECON).
    """
    rows = []
    for m in detector_methods(ev):
        for cls, bins in m.detection_rate.items():
            if cls == "all":
                continue
            for label, cell in bins.items():
                edges = bin_edges(label)
                if edges is None:
                    continue
                rc = getattr(cell, level)
                rows.append({"method": m.label, "cls": cls, "bin_lo_m": edges[0], "bin_hi_m": edges[1],
                             "rate": rc.rate, "ci_lo": rc.low, "ci_hi": rc.high, "n": rc.total})
    return pd.DataFrame(rows, columns=list(DR_COLUMNS))


def pooled_rate_within(method: MethodEvaluation, max_m: float, cls: str = "all", level: str = "frame") -> tuple[float, int]:
    """Pooled detection rate over the finite bins ending at or before ``max_m``: ``(rate, instances)``."""
    bins = method.detection_rate.get(cls, {})
    hits = total = 0
    for label, cell in bins.items():
        edges = bin_edges(label)
        if edges is not None and edges[1] <= max_m:
            rc = getattr(cell, level)
            hits += rc.hits
            total += rc.total
    return (hits / total if total else math.nan), total


def false_positive_frame(ev: RunEvaluation) -> pd.DataFrame:
    """FP rate per detector with its interval (columns :data:`FP_COLUMNS`); detectors without FP data are left out."""
    rows = []
    for m in detector_methods(ev):
        fp = m.false_positives
        if fp is None:
            continue
        lo, hi = fp_interval(fp)
        rows.append({"method": m.label, "fp_rate": fp.fp_rate, "ci_lo": lo, "ci_hi": hi, "fp": fp.fp, "tp": fp.tp,
                     "fp_per_frame": fp.fp_per_frame, "duplicates": fp.duplicates,
                     "fp_rate_one_to_one": fp.fp_rate_one_to_one})
    return pd.DataFrame(rows, columns=[*FP_COLUMNS, "duplicates", "fp_rate_one_to_one"])


def fp_interval(fp) -> tuple[float, float]:
    """The FP rate's 95 % interval: evaluation's bootstrap over frames, or a Wilson interval for older files."""
    lo, hi = getattr(fp, "fp_rate_low", math.nan), getattr(fp, "fp_rate_high", math.nan)
    if math.isfinite(lo) and math.isfinite(hi):
        return lo, hi
    return wilson_interval(fp.fp, fp.fp + fp.tp, WILSON_CONFIDENCE)


def wilson_interval(hits: int, total: int, confidence: float) -> tuple[float, float]:
    """Wilson score interval of ``hits / total`` (NaN, NaN when ``total`` is 0)."""
    if total <= 0:
        return math.nan, math.nan
    z = NormalDist().inv_cdf(0.5 + confidence / 2)
    p = hits / total
    denom = 1 + z * z / total
    centre = (p + z * z / (2 * total)) / denom
    half = z * math.sqrt(p * (1 - p) / total + z * z / (4 * total * total)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def timing_frame(ev: RunEvaluation) -> pd.DataFrame:
    """Mean ms/frame per method label and stage, the per-frame total left out (columns :data:`TIMING_COLUMNS`)."""
    rows = [{"method": m.label, "stage": stage, "ms_per_frame": st.mean_ms}
            for m in ev.methods.values() for stage, st in m.timing.stages.items() if stage != TOTAL_STAGE]
    return pd.DataFrame(rows, columns=list(TIMING_COLUMNS))


def timing_summary_table(ev: RunEvaluation) -> pd.DataFrame:
    """Per method: median, p95 and mean of the per-frame total, frames, processing sizes and CPU."""
    rows = []
    for m in ev.methods.values():
        total = m.timing.stages.get(TOTAL_STAGE)
        rows.append({
            "method": m.label,
            "median ms/frame": total.median_ms if total else math.nan,
            "p95 ms/frame": total.p95_ms if total else math.nan,
            "mean ms/frame": total.mean_ms if total else math.nan,
            "frames": total.frames if total else 0,
            "image size": ", ".join(f"{w}x{h}" for w, h in m.timing.image_sizes),
            "CPU": m.timing.cpu,
        })
    return pd.DataFrame(rows)


def localisation_table(ev: RunEvaluation) -> pd.DataFrame:
    """Recall and localisation per detector (one-to-one matches, no group rule)."""
    rows = [{"method": m.label, "instances": m.localisation.instances, "matches": m.localisation.matches,
             "recall": m.localisation.recall, "mean centre error (px)": m.localisation.mean_centre_error_px,
             "mean IoU": m.localisation.mean_iou} for m in detector_methods(ev)]
    return pd.DataFrame(rows)


def pixel_table(ev: RunEvaluation) -> pd.DataFrame:
    """CDnet metrics per detector and clip, plus the CDnet mean over clips (empty without label images)."""
    rows = []
    for m in detector_methods(ev):
        if m.pixel is None:
            continue
        for clip, metrics in [*m.pixel.per_clip.items(), ("mean of clips", m.pixel.mean)]:
            rows.append({"method": m.label, "clip": clip, **{k: v for k, v in metrics.to_dict().items()}})
    return pd.DataFrame(rows)


def tracking_table(ev: RunEvaluation) -> pd.DataFrame:
    """[P]'s tracking numbers per detector + tracker, beside the paper's values (reference columns)."""
    from omnibench.reporting.reference import load_paper_reference

    paper = load_paper_reference()
    rows = []
    for m in tracker_methods(ev):
        t = m.tracking
        if t is None:
            continue
        rows.append({
            "method": m.label,
            "mean |p_pred - p_det| (px)": t.innovation_px,
            "[P] mean difference, reference (px)": paper.mean_position_difference_px,
            "pairs": t.innovation_pairs,
            "matching error rate (%)": 100 * t.matching_error_rate if np.isfinite(t.matching_error_rate) else math.nan,
            "[P] matching error, reference (%)": paper.matching_error_rate_percent,
            "associations": t.associations,
            "position error vs GT (px)": t.position_error_px,
            "position error vs GT (m)": t.position_error_m,
        })
    return pd.DataFrame(rows)


def mot_table(ev: RunEvaluation) -> pd.DataFrame:
    """CLEAR MOT, identity and HOTA metrics per detector + tracker (spec §7.3; empty when no clip has identities)."""
    rows = []
    for m in tracker_methods(ev):
        t = m.tracking
        if t is None or not t.clear:
            continue
        row: dict[str, object] = {"method": m.label}
        row.update({title: t.clear.get(key, math.nan) for key, title in _CLEAR_COLUMNS})
        row.update({title: t.hota.get(key, math.nan) for key, title in _HOTA_COLUMNS})
        rows.append(row)
    return pd.DataFrame(rows)


_CLEAR_COLUMNS = (("mota", "MOTA"), ("motp", "MOTP"), ("motp_unit", "MOTP unit"), ("idf1", "IDF1"), ("idp", "IDP"),
                  ("idr", "IDR"), ("idsw", "IDSW"), ("frag", "Frag"), ("mt", "MT"), ("pt", "PT"), ("ml", "ML"))
_HOTA_COLUMNS = (("hota", "HOTA"), ("deta", "DetA"), ("assa", "AssA"), ("loca", "LocA"))
