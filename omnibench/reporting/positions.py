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
from omnibench.reporting.figures.tracking import DIFF_COLUMNS

#: Class given to tracks whose detections never matched a ground-truth object.
UNMATCHED = "unmatched"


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
        (``omnibench.evaluation.api.MATCH_COLUMNS``): its ``track`` rows give the scored
        frames and the matched objects, its ``gt`` rows the objects' classes.
    width : float or None
        Image width when periodic.
    """
    matches = matches[["kind", "frame", "track_id", "object", "cls"]]  # rows are taken of these columns only
    scored = matches.loc[matches["kind"] == "track", ["frame", "track_id"]].drop_duplicates()
    tracks = tracks[["frame", "track_id", "det", "pred_x", "pred_y"]]
    assoc = tracks[(tracks["det"] >= 0) & tracks["pred_x"].notna()]
    assoc = assoc.merge(scored.astype({"frame": "int64", "track_id": "int64"}),
                        on=["frame", "track_id"], how="inner") if len(scored) else assoc.iloc[0:0]
    joined = assoc.merge(detections[["frame", "det", "cx", "cy"]], on=["frame", "det"], how="inner")
    dx = wrapped_dx_array(joined["pred_x"].to_numpy(float), joined["cx"].to_numpy(float), width)
    dy = joined["pred_y"].to_numpy(float) - joined["cy"].to_numpy(float)
    out = pd.DataFrame({"frame": joined["frame"].to_numpy(np.int64), "track_id": joined["track_id"].to_numpy(np.int64),
                        "diff_px": np.hypot(dx, dy)})
    classes = track_classes(matches)
    lookup = {int(t): str(c) for t, c in zip(classes.index.tolist(), classes.tolist(), strict=True)}
    out["cls"] = [lookup.get(t, UNMATCHED) for t in out["track_id"].tolist()]  # a dict, not Series.get per row
    return out.sort_values(["track_id", "frame"], kind="stable").reset_index(drop=True)


def track_classes(matches: pd.DataFrame) -> pd.Series:
    """Track id -> class of its majority ground-truth object (ties: the lower object key)."""
    matches = matches[["kind", "track_id", "object", "cls"]]  # rows are taken of these columns only
    tracks = matches[(matches["kind"] == "track") & (matches["object"].fillna(-1) >= 0)]
    objects = matches[matches["kind"] == "gt"][["object", "cls"]].dropna().drop_duplicates("object")
    if tracks.empty or objects.empty:
        return pd.Series(dtype=str)
    counts = tracks.groupby(["track_id", "object"]).size().rename("n").reset_index()
    counts = counts.sort_values(["track_id", "n", "object"], ascending=[True, False, True], kind="stable")
    majority = counts.drop_duplicates("track_id").merge(objects, on="object", how="left")
    return pd.Series(majority["cls"].astype(str).to_numpy(), index=majority["track_id"].astype(np.int64).to_numpy())


def with_labels(diffs: pd.DataFrame, method: str, tracker: str, clip_id: str) -> pd.DataFrame:
    """Add the ``method``, ``tracker`` and ``clip_id`` columns of the figure table (:data:`DIFF_COLUMNS`)."""
    return diffs.assign(method=method, tracker=tracker, clip_id=clip_id)[list(DIFF_COLUMNS)]
