"""The table the report opens with: one row per method, the numbers a reader looks for first.

Per detector: the detection rate of moving objects within [P]'s range (25 m, [P] Sec. V-B; object
level, frame level where the clips have no track ids) and the false-positive rate in both readings
(FP/(TP+FP) as [P] Table 1 is reproduced, and one-to-one: every detection beyond one per object is
false), each with its 95 % interval; per detector + tracker: MOTA, IDF1 and HOTA; for every method its
mean time per frame. Everything is read from ``metrics.json`` (``docs/metrics.md``); nothing is
recomputed. A cell that does not apply to its row (tracking figures of a detector alone, detection and FP of a
pipeline, whose detections are its detector's row) reads :data:`NOT_APPLICABLE`, and a number the run does not
have because nothing was scored reads ``n/a (<reason>)`` (``docs/report.md``, First screen).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import pandas as pd

from omnibench.evaluation.detection_rate import ALL, DetectionRateCell, RateCI
from omnibench.evaluation.families.detection_rate import cell_at
from omnibench.evaluation.families.false_positives import fp_rate_absence
from omnibench.evaluation.families.motion import state_cells, within_state
from omnibench.evaluation.families.tracking import NO_MATCHES, NO_OBJECTS_SCORED
from omnibench.evaluation.results import MethodEvaluation, RunEvaluation
from omnibench.reporting.content import TableBlock
from omnibench.reporting.style import MethodStyles
from omnibench.reporting.tidy import TOTAL_STAGE

#: Column headings of the overview table (``within`` is [P]'s range in metres).
METHOD, DETECTION, FP_PAPER, FP_ONE_TO_ONE = "method", "detection, moving within {within:g} m", \
    "FP rate FP/(TP+FP)", "FP rate one-to-one"
MOTA, IDF1, HOTA, MS = "MOTA", "IDF1", "HOTA", "ms / frame (mean)"
#: A cell that does not apply to its row; the caption says so.
NOT_APPLICABLE = "\u2013"
#: Why a cell that applies has no number (``n/a (<reason>)``).
NO_OBJECT_SCORED, NO_TRACKS_SCORED, NO_TRACK_IDS, NO_TIMING = (
    "no annotated object scored", "no track scored", "no track ids in the ground truth", "no timing recorded")


def overview_table(ev: RunEvaluation, styles: MethodStyles, within_m: float) -> TableBlock:
    """One row per method of the run: detectors in style order, then their detector + tracker pipelines.

    Parameters
    ----------
    ev : RunEvaluation
        The run's ``metrics.json``.
    styles : MethodStyles
        The report's method styles (their order: [P]'s methods first).
    within_m : float
        [P]'s range for its detection claim, metres (25).

    Returns
    -------
    TableBlock
        Table ``overview-table``; rates read ``93.0 % [86.2, 98.5]`` (95 % interval), an en dash
        (:data:`NOT_APPLICABLE`) where a number does not apply (tracking figures of a detector alone,
        detection and FP of a pipeline: its detector's row) and ``n/a (<reason>)`` where nothing was scored.
    """
    detection = DETECTION.format(within=within_m)
    detectors = [m for m in ev.methods.values() if m.tracker is None]
    pipelines = [m for m in ev.methods.values() if m.tracker is not None]
    order = {label: i for i, label in enumerate(styles.ordered([m.label for m in detectors]))}
    detectors.sort(key=lambda m: order[m.label])
    pipelines.sort(key=lambda m: (order.get(m.detector, len(order)), m.label))
    rows = []
    for m in detectors:
        fp = m.false_positives
        absent = fp_rate_absence(fp)
        rows.append({METHOD: m.label, detection: _detection(m, within_m),
                     FP_PAPER: _rate(fp.fp_rate, fp.fp_rate_low, fp.fp_rate_high, absent) if fp else _na(absent),
                     FP_ONE_TO_ONE: _rate(fp.fp_rate_one_to_one, fp.fp_rate_one_to_one_low,
                                          fp.fp_rate_one_to_one_high, absent) if fp else _na(absent),
                     MOTA: NOT_APPLICABLE, IDF1: NOT_APPLICABLE, HOTA: NOT_APPLICABLE, MS: _ms(m)})
    for m in pipelines:
        t = m.tracking
        clear: Mapping[str, object] = t.clear if t is not None else {}
        hota: Mapping[str, object] = t.hota if t is not None else {}
        why = _tracking_absence(m)
        rows.append({METHOD: m.label, detection: NOT_APPLICABLE, FP_PAPER: NOT_APPLICABLE, FP_ONE_TO_ONE: NOT_APPLICABLE,
                     MOTA: _score(clear.get("mota"), why), IDF1: _score(clear.get("idf1"), why),
                     HOTA: _score(hota.get("hota"), why), MS: _ms(m)})
    frame = pd.DataFrame(rows, columns=[METHOD, detection, FP_PAPER, FP_ONE_TO_ONE, MOTA, IDF1, HOTA, MS])
    note = ("Brackets: 95 % intervals. Detection: moving objects nearer than "
            f"{within_m:g} m, all classes, object level (frames where the clips have no track ids). FP rate: "
            "FP/(TP+FP) as [P] Table 1 is reproduced (a second box on a detected object is no FP), and one-to-one "
            "(it is). A detector + tracker row gives the tracking figures; its detections are its detector's row. "
            f"{NOT_APPLICABLE} : not applicable; n/a (reason): nothing was scored for it. Definitions: docs/metrics.md.")
    return TableBlock("overview-table", "Results per method", frame, note)


def _detection(m: MethodEvaluation, within_m: float) -> str:
    """The rate of moving objects within ``within_m`` (objects; frames without track ids), else of all objects."""
    cell = cell_at(state_cells(m.motion_detection_rate, within_state(within_m)), ALL, ALL)
    if cell is not None and cell.frame.total:
        return _level(cell, "")
    overall = cell_at(m.detection_rate, ALL, ALL)
    if overall is not None and overall.frame.total:
        return _level(overall, ", all distances")
    return _na(NO_OBJECT_SCORED)


def _level(cell: DetectionRateCell, where: str) -> str:
    rc: RateCI = cell.object if cell.object.total else cell.frame
    suffix = "" if cell.object.total and not where else f" ({'objects' if cell.object.total else 'frames'}{where})"
    return _rate(rc.rate, rc.low, rc.high) + suffix


def _na(reason: str | None) -> str:
    """``n/a (<reason>)``: a number that applies to the row but was not computed."""
    return f"n/a ({reason or 'not computed'})"


def _tracking_absence(m: MethodEvaluation) -> str:
    """Why a pipeline's MOTA, IDF1 or HOTA may be absent: nothing tracked, no identities, no object or no match."""
    t = m.tracking
    if t is None:
        return NO_TRACKS_SCORED
    if not t.clear:
        return NO_TRACK_IDS
    return NO_OBJECTS_SCORED if t.clear.get("gt", 0) == 0 else NO_MATCHES


def _rate(rate: float, low: float, high: float, absent: str | None = None) -> str:
    """``12.3 % [10.1, 14.8]``; no brackets without an interval; ``n/a (absent)`` without a rate."""
    if rate is None or not math.isfinite(rate):
        return _na(absent)
    if low is None or high is None or not (math.isfinite(low) and math.isfinite(high)):
        return f"{100 * rate:.1f} %"
    return f"{100 * rate:.1f} % [{100 * low:.1f}, {100 * high:.1f}]"


def _score(value: object, absent: str) -> str:
    return f"{float(value):.3f}" if isinstance(value, int | float) and math.isfinite(value) else _na(absent)


def _ms(m: MethodEvaluation) -> str:
    total = m.timing.stages.get(TOTAL_STAGE)
    return f"{total.mean_ms:.1f}" if total is not None and math.isfinite(total.mean_ms) else _na(NO_TIMING)
