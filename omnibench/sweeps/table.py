"""The tidy table of a sweep: one row per point, its swept parameter values and its headline metrics (``docs/sweeps.md``).

Every number is read from the run's stored evaluation (``metrics.json``, schema in
``docs/metrics.md``); nothing is recomputed. The headline detection rate is the frame-level
rate of class ``all`` in distance bin ``all`` with its bootstrap interval: it is
the only pooled detection rate the ``detection_rate`` family stores with an interval. The
family keeps no cell "within 25 m" (the scope of [P] Fig. 16's "very high" statement), so
that rate is given beside it as a pooled ratio of the bins that end at or before 25 m, without
an interval (RECON: an interval there would need the per-object counts of every job).
Column meanings: ``docs/sweeps.md``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import pandas as pd

from omnibench.evaluation.families.detection_rate import cell_at, class_bins, pooled_within
from omnibench.evaluation.families.false_positives import fp_interval
from omnibench.evaluation.results import MethodEvaluation, RunEvaluation
from omnibench.sweeps.points import SweepPoint

#: Prefix of the swept-parameter columns (``param.min_contour_length``).
PARAM_PREFIX = "param."
#: Distance of the pooled "near" detection rate ([P] Fig. 16 and Sec. VI: "very high ... within 25 m").
NEAR_M = 25.0
#: Columns of every sweep table, before the parameter columns are inserted after :data:`ID_COLUMNS`.
ID_COLUMNS = ("label", "method", "component", "kind", "status")
METRIC_COLUMNS = (
    "dr", "dr_low", "dr_high", "dr_units", "dr_instances",
    "dr_near", "dr_near_instances",
    "fp_rate", "fp_rate_low", "fp_rate_high", "fp", "tp",
    "ms_per_frame", "ms_per_frame_median",
    "mota", "idf1", "hota",
)
#: ``status`` of a point whose label has a result in ``metrics.json`` / has none (its job failed).
OK, NO_RESULT = "ok", "no result"


def param_columns(table: pd.DataFrame) -> list[str]:
    """The swept-parameter columns of a sweep table, in table order."""
    return [c for c in table.columns if c.startswith(PARAM_PREFIX)]


def sweep_table(evaluation: RunEvaluation, points: Sequence[SweepPoint], near_m: float = NEAR_M) -> pd.DataFrame:
    """One row per sweep point with its parameters and headline metrics (``docs/sweeps.md``).

    Parameters
    ----------
    evaluation : RunEvaluation
        The run's stored evaluation.
    points : sequence of SweepPoint
        The run's points (``sweep_points.json``), in their order.
    near_m : float
        Upper distance of the pooled ``dr_near`` rate (bins ending at or before it).

    Returns
    -------
    DataFrame
        Columns :data:`ID_COLUMNS`, one ``param.<name>`` column per swept parameter (first seen
        first; empty where a point's method does not sweep it), then :data:`METRIC_COLUMNS`. A
        detector point is the method label equal to its label; a tracker point gives one row per
        method label ``<detector>+<label>``. Rates are fractions; a point without a result keeps
        its row with status ``no result`` and NaN metrics.
    """
    rows: list[dict[str, Any]] = []
    for point in points:
        methods = _methods_of(evaluation, point)
        if not methods:
            rows.append({**_identity(point, point.label, NO_RESULT), **_metrics(None, near_m)})
        for m in methods:
            rows.append({**_identity(point, m.label, OK), **_metrics(m, near_m)})
    names = list(dict.fromkeys(k for p in points for k in p.params))
    columns = [*ID_COLUMNS, *(PARAM_PREFIX + n for n in names), *METRIC_COLUMNS]
    table = pd.DataFrame(rows, columns=columns)
    for name in names:
        table[PARAM_PREFIX + name] = _uniform(table[PARAM_PREFIX + name])
    return table


def _methods_of(evaluation: RunEvaluation, point: SweepPoint) -> list[MethodEvaluation]:
    if point.kind == "detector":
        m = evaluation.methods.get(point.label)
        return [m] if m is not None and m.tracker is None else []
    return [m for m in evaluation.methods.values() if m.tracker == point.label]


def _identity(point: SweepPoint, label: str, status: str) -> dict[str, Any]:
    return {"label": label, "method": point.method, "component": point.component, "kind": point.kind,
            "status": status, **{PARAM_PREFIX + k: v for k, v in point.params.items()}}


def _metrics(m: MethodEvaluation | None, near_m: float) -> dict[str, float]:
    out = dict.fromkeys(METRIC_COLUMNS, math.nan)
    if m is None:
        return out
    cell = cell_at(m.detection_rate)
    if cell is not None:
        out.update(dr=cell.frame.rate, dr_low=cell.frame.low, dr_high=cell.frame.high, dr_units=cell.frame.units,
                   dr_instances=cell.frame.total)
    out["dr_near"], out["dr_near_instances"] = pooled_within(class_bins(m.detection_rate), near_m)
    fp = m.false_positives
    if fp is not None:
        lo, hi = fp_interval(fp)
        out.update(fp_rate=fp.fp_rate, fp_rate_low=lo, fp_rate_high=hi, fp=fp.fp, tp=fp.tp)
    total = m.timing.stages.get("total")
    if total is not None:
        out.update(ms_per_frame=total.mean_ms, ms_per_frame_median=total.median_ms)
    t = m.tracking
    if t is not None:
        out.update(mota=t.clear.get("mota", math.nan), idf1=t.clear.get("idf1", math.nan),
                   hota=t.hota.get("hota", math.nan))
    return {k: (math.nan if v is None else float(v)) for k, v in out.items()}


def _uniform(column: pd.Series) -> pd.Series:
    """A parameter column Parquet can store: numbers stay numbers (integers nullable), mixed kinds become text."""
    present = column.dropna()
    kinds = {type(v) for v in present}
    if kinds == {int}:
        return column.astype("Int64")  # integers stay integers beside the points that do not sweep them
    if kinds <= {int, float} or kinds <= {bool} or kinds <= {str}:
        return column
    return column.map(lambda v: None if v is None or (isinstance(v, float) and math.isnan(v)) else str(v))
