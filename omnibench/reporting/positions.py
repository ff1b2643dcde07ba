"""Per-frame differences between predicted and detected positions, from a job's stored tables.

The data of [P] Figs. 17-18: for every association of a track with a detection, the
distance ``|p_pred - p_det|`` (x taken across the ERP seam), the quantity whose mean
``metrics.json`` reports as ``tracking.innovation_px`` (``docs/reconstructions.md#tracking-error-figures``,
RECON). Each track is given the class of the ground-truth object its detections matched
most often (from the evaluation's match table), ``unmatched`` when they never matched.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from omnibench.camera.seam import wrapped_dx_array
from omnibench.errors import OmnibenchError
from omnibench.reporting.figures.tracking import DIFF_COLUMNS

#: Class given to tracks whose detections never matched a ground-truth object.
UNMATCHED = "unmatched"
#: The columns of a match table that :func:`position_differences` reads.
MATCH_COLUMNS_USED = ("kind", "frame", "track_id", "object", "cls")
#: The columns of the detection and track tables that :func:`position_differences` reads.
DETECTION_COLUMNS_USED = ("frame", "det", "cx", "cy")
TRACK_COLUMNS_USED = ("frame", "track_id", "det", "pred_x", "pred_y")


def position_differences(tracks: pd.DataFrame, detections: pd.DataFrame, matches: pd.DataFrame,
                         width: float | None) -> pd.DataFrame:
    """``frame, track_id, cls, diff_px`` of every scored association with a prediction.

    Parameters
    ----------
    tracks : DataFrame
        Track table (``omnibench.records.TRACK_COLUMNS``).
    detections : DataFrame
        Detection table (``omnibench.records.DETECTION_COLUMNS``).
    matches : DataFrame
        The evaluation's match table of this detector + tracker
        (``omnibench.evaluation.api.MATCH_COLUMNS``; :data:`MATCH_COLUMNS_USED` are enough): its ``track`` rows
        give the scored frames and the matched objects, its ``gt`` rows the objects' classes.
    width : float or None
        Image width when periodic.
    """
    is_track = (matches["kind"] == "track").to_numpy(dtype=bool, na_value=False)
    scored = (matches["frame"][is_track].to_numpy(dtype=np.int64), matches["track_id"][is_track].to_numpy(dtype=np.int64))
    frame = tracks["frame"].to_numpy(dtype=np.int64)
    track_id = tracks["track_id"].to_numpy(dtype=np.int64)
    det = tracks["det"].to_numpy(dtype=np.int64)
    pred_x, pred_y = tracks["pred_x"].to_numpy(dtype=float), tracks["pred_y"].to_numpy(dtype=float)
    keep = (det >= 0) & ~np.isnan(pred_x) & _pairs_in((frame, track_id), scored)
    frame, track_id, det, pred_x, pred_y = frame[keep], track_id[keep], det[keep], pred_x[keep], pred_y[keep]
    row, found = _rows_of((frame, det), (detections["frame"].to_numpy(dtype=np.int64),
                                          detections["det"].to_numpy(dtype=np.int64)))
    frame, track_id, pred_x, pred_y, row = frame[found], track_id[found], pred_x[found], pred_y[found], row[found]
    dx = wrapped_dx_array(pred_x, detections["cx"].to_numpy(dtype=float)[row], width)
    dy = pred_y - detections["cy"].to_numpy(dtype=float)[row]
    order = np.lexsort((frame, track_id))  # by track, then frame (stable)
    out = pd.DataFrame({"frame": frame[order], "track_id": track_id[order], "diff_px": np.hypot(dx, dy)[order]})
    classes = track_classes(matches)
    lookup = {int(t): str(c) for t, c in zip(classes.index.tolist(), classes.tolist(), strict=True)}
    out["cls"] = [lookup.get(t, UNMATCHED) for t in out["track_id"].tolist()]  # a dict, not Series.get per row
    return out


def _pairs_in(pairs: tuple[np.ndarray, np.ndarray], among: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Whether each ``(a, b)`` of ``pairs`` is one of ``among`` (two integer arrays each)."""
    if len(among[0]) == 0:
        return np.zeros(len(pairs[0]), dtype=bool)
    return pd.MultiIndex.from_arrays(pairs).isin(pd.MultiIndex.from_arrays(among))


def _rows_of(keys: tuple[np.ndarray, np.ndarray], table: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The row of ``table`` holding each ``(a, b)`` of ``keys`` and whether there is one (its pairs are unique)."""
    index = pd.MultiIndex.from_arrays(table)
    if not index.is_unique:
        raise OmnibenchError("detections", "a frame holds two detections of one number")
    row = index.get_indexer(pd.MultiIndex.from_arrays(keys))
    return np.maximum(row, 0), row >= 0


def track_classes(matches: pd.DataFrame) -> pd.Series:
    """Track id -> class of its majority ground-truth object (ties: the lower object key)."""
    kind = matches["kind"]
    on_object = ((kind == "track") & (matches["object"].fillna(-1) >= 0) & matches["track_id"].notna()).to_numpy(
        dtype=bool, na_value=False)
    is_gt = ((kind == "gt") & matches["object"].notna() & matches["cls"].notna()).to_numpy(dtype=bool, na_value=False)
    if not on_object.any() or not is_gt.any():
        return pd.Series(dtype=str)
    objects, first = np.unique(matches["object"][is_gt].to_numpy(dtype=np.int64), return_index=True)
    # an object's first class (its first ground-truth row's)
    cls_of: dict[int, object] = dict(zip(objects.tolist(), matches["cls"][is_gt].iloc[first].astype(str).tolist(),
                                         strict=True))
    track = matches["track_id"][on_object].to_numpy(dtype=np.int64)
    obj = matches["object"][on_object].to_numpy(dtype=np.int64)
    order = np.lexsort((obj, track))
    track, obj = track[order], obj[order]
    first = np.flatnonzero(np.r_[True, (track[1:] != track[:-1]) | (obj[1:] != obj[:-1])])
    track, obj, n = track[first], obj[first], np.diff(np.r_[first, len(order)])  # each (track, object) pair, counted
    best = np.lexsort((obj, -n, track))  # per track: most matches first, then the lower object
    track, obj = track[best], obj[best]
    top = np.r_[True, track[1:] != track[:-1]]
    return pd.Series(np.array([cls_of.get(int(o), np.nan) for o in obj[top]], dtype=object), index=track[top])


def with_labels(diffs: pd.DataFrame, method: str, tracker: str, clip_id: str) -> pd.DataFrame:
    """Add the ``method``, ``tracker`` and ``clip_id`` columns of the figure table (:data:`DIFF_COLUMNS`)."""
    return diffs.assign(method=method, tracker=tracker, clip_id=clip_id)[list(DIFF_COLUMNS)]
