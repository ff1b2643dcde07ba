"""Tidy tables from a run's stored evaluation (``metrics.json``), for the figures and tables.

Nothing is recomputed from detections here: every number is read from
:class:`omnibench.evaluation.results.RunEvaluation`; the only derived values are
pooled rates over several distance bins (``sum(hits) / sum(total)``). The plain tables
of a metric family (localisation, CDnet, MOT) are the family's own
(:meth:`omnibench.evaluation.family.MetricFamily.table`); these are the ones the
report's figures need.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from omnibench.evaluation.bins import DistanceBin
from omnibench.evaluation.detection_rate import ALL, unit_name
from omnibench.evaluation.families.detection_rate import Level, class_bins, pooled_within
from omnibench.evaluation.families.false_positives import fp_interval
from omnibench.evaluation.results import MethodEvaluation, RunEvaluation
from omnibench.reporting.figures.detection_rate import DR_COLUMNS
from omnibench.reporting.figures.false_positives import FP_COLUMNS
from omnibench.reporting.figures.timing import TIMING_COLUMNS

#: Name of the per-frame total in the timing summaries (not a stage).
TOTAL_STAGE = "total"


def detector_methods(ev: RunEvaluation) -> list[MethodEvaluation]:
    """Detector-only methods (no tracker), in ``metrics.json`` order."""
    return [m for m in ev.methods.values() if m.tracker is None]


def tracker_methods(ev: RunEvaluation) -> list[MethodEvaluation]:
    """Detector + tracker methods, in ``metrics.json`` order."""
    return [m for m in ev.methods.values() if m.tracker is not None]


def detection_rate_table(ev: RunEvaluation, level: Level = "frame") -> pd.DataFrame:
    """Detection rate per detector, class and finite distance bin (columns :data:`DR_COLUMNS`, ``units`` and ``unit``).

    ``units`` counts the independent units of the interval and ``unit`` names them (``object``,
    ``frame block`` on clips without track ids, ``unit`` when mixed).

    Parameters
    ----------
    ev : RunEvaluation
        The run's evaluation.
    level : {"frame", "object"}
        Instance-level or object-level rates (``docs/metrics.md``, ``docs/reconstructions.md#frame-and-object-level``, RECON).
    """
    rows = []
    for m in detector_methods(ev):
        for cls, bins in m.detection_rate.items():
            if cls == ALL:
                continue
            for label, cell in bins.items():
                found = DistanceBin.parse(label)
                if found is None:
                    continue
                rc = getattr(cell, level)
                rows.append({"method": m.label, "cls": cls, "bin_lo_m": found.lo_m, "bin_hi_m": found.hi_m,
                             "rate": rc.rate, "ci_lo": rc.low, "ci_hi": rc.high, "n": rc.total, "units": rc.units,
                             "unit": unit_name(rc)})
    return pd.DataFrame(rows, columns=[*DR_COLUMNS, "units", "unit"])


def pooled_rate_within(method: MethodEvaluation, max_m: float, cls: str = ALL, level: Level = "frame"
                       ) -> tuple[float, int]:
    """Pooled detection rate over the finite bins ending at or before ``max_m``: ``(rate, instances)``."""
    return pooled_within(class_bins(method.detection_rate, cls), max_m, level)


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
                     "fp_rate_one_to_one": fp.fp_rate_one_to_one, "units": fp.fp_rate_units})
    return pd.DataFrame(rows, columns=[*FP_COLUMNS, "duplicates", "fp_rate_one_to_one", "units"])


def timing_frame(ev: RunEvaluation) -> pd.DataFrame:
    """Mean ms/frame per method label and stage, the per-frame total left out (columns :data:`TIMING_COLUMNS`)."""
    rows = [{"method": m.label, "stage": stage, "ms_per_frame": st.mean_ms}
            for m in ev.methods.values() for stage, st in m.timing.stages.items() if stage != TOTAL_STAGE]
    return pd.DataFrame(rows, columns=list(TIMING_COLUMNS))


def timing_summary_table(ev: RunEvaluation) -> pd.DataFrame:
    """Per method: median, p95 and mean of the per-frame total, frames, processing sizes, CPU and shared stages.

    ``shared stages``: the stages measured once per frame for several jobs of a pass over a clip, with the mean
    number of jobs per measurement (their full time is in the total: ``docs/metrics.md``, timing).
    """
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
            "shared stages": ", ".join(f"{stage} (x{sh.jobs_mean:.1f})" for stage, sh in m.timing.shared.items()),
        })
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
