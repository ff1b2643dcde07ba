"""The table the report opens with: one row per method, the numbers a reader looks for first.

Per detector: the detection rate of moving objects within [P]'s range (25 m, [P] Sec. V-B; object
level, frame level where the clips have no track ids) and the false-positive rate in both readings
(FP/(TP+FP) as [P] Table 1 is reproduced, and one-to-one: every detection beyond one per object is
false), each with its 95 % interval; per detector + tracker: MOTA, IDF1 and HOTA; for every method its
mean time per frame. Everything is read from ``metrics.json`` (``docs/metrics.md``); nothing is
recomputed, and a number the run does not have is left empty (``docs/report.md``, First screen).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import pandas as pd

from omnibench.evaluation.detection_rate import ALL, DetectionRateCell, RateCI
from omnibench.evaluation.families.detection_rate import cell_at
from omnibench.evaluation.families.motion import state_cells, within_state
from omnibench.evaluation.results import MethodEvaluation, RunEvaluation
from omnibench.reporting.content import TableBlock
from omnibench.reporting.style import MethodStyles
from omnibench.reporting.tidy import TOTAL_STAGE

#: Column headings of the overview table (``within`` is [P]'s range in metres).
METHOD, DETECTION, FP_PAPER, FP_ONE_TO_ONE = "method", "detection, moving within {within:g} m", \
    "FP rate FP/(TP+FP)", "FP rate one-to-one"
MOTA, IDF1, HOTA, MS = "MOTA", "IDF1", "HOTA", "ms / frame (mean)"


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
        Table ``overview-table``; rates read ``93.0 % [86.2, 98.5]`` (95 % interval), empty where a
        number does not apply (tracking figures of a detector alone, detection of a pipeline: its
        detector's row) or was not computed.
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
        rows.append({METHOD: m.label, detection: _detection(m, within_m),
                     FP_PAPER: _rate(fp.fp_rate, fp.fp_rate_low, fp.fp_rate_high) if fp else "",
                     FP_ONE_TO_ONE: _rate(fp.fp_rate_one_to_one, fp.fp_rate_one_to_one_low,
                                          fp.fp_rate_one_to_one_high) if fp else "",
                     MOTA: "", IDF1: "", HOTA: "", MS: _ms(m)})
    for m in pipelines:
        t = m.tracking
        clear: Mapping[str, object] = t.clear if t is not None else {}
        hota: Mapping[str, float] = t.hota if t is not None else {}
        rows.append({METHOD: m.label, detection: "", FP_PAPER: "", FP_ONE_TO_ONE: "",
                     MOTA: _score(clear.get("mota")), IDF1: _score(clear.get("idf1")), HOTA: _score(hota.get("hota")),
                     MS: _ms(m)})
    frame = pd.DataFrame(rows, columns=[METHOD, detection, FP_PAPER, FP_ONE_TO_ONE, MOTA, IDF1, HOTA, MS])
    note = ("Brackets: 95 % intervals. Detection: moving objects nearer than "
            f"{within_m:g} m, all classes, object level (frames where the clips have no track ids). FP rate: "
            "FP/(TP+FP) as [P] Table 1 is reproduced (a second box on a detected object is no FP), and one-to-one "
            "(it is). A detector + tracker row gives the tracking figures; its detections are its detector's row. "
            "Definitions: docs/metrics.md.")
    return TableBlock("overview-table", "Results per method", frame, note)


def _detection(m: MethodEvaluation, within_m: float) -> str:
    """The rate of moving objects within ``within_m`` (objects; frames without track ids), else of all objects."""
    cell = cell_at(state_cells(m.motion_detection_rate, within_state(within_m)), ALL, ALL)
    if cell is not None and cell.frame.total:
        return _level(cell, "")
    overall = cell_at(m.detection_rate, ALL, ALL)
    if overall is not None and overall.frame.total:
        return _level(overall, ", all distances")
    return ""


def _level(cell: DetectionRateCell, where: str) -> str:
    rc: RateCI = cell.object if cell.object.total else cell.frame
    suffix = "" if cell.object.total and not where else f" ({'objects' if cell.object.total else 'frames'}{where})"
    return _rate(rc.rate, rc.low, rc.high) + suffix


def _rate(rate: float, low: float, high: float) -> str:
    """``12.3 % [10.1, 14.8]``; no brackets without an interval; empty without a rate."""
    if rate is None or not math.isfinite(rate):
        return ""
    if low is None or high is None or not (math.isfinite(low) and math.isfinite(high)):
        return f"{100 * rate:.1f} %"
    return f"{100 * rate:.1f} % [{100 * low:.1f}, {100 * high:.1f}]"


def _score(value: object) -> str:
    return f"{float(value):.3f}" if isinstance(value, int | float) and math.isfinite(value) else ""


def _ms(m: MethodEvaluation) -> str:
    total = m.timing.stages.get(TOTAL_STAGE)
    return f"{total.mean_ms:.1f}" if total is not None and math.isfinite(total.mean_ms) else ""
