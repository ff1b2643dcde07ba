"""The ground truth of a clip as one flat table in the detector's image (``docs/metrics.md``).

Boxes are scaled from the clip's reference frame (``ClipInfo.ref_size``) to the image the
detector worked in (``Box.scaled``); only scored frames are kept (the clip's evaluated
range, minus the background-learning warm-up, RECON). The ground distance of an object
is the annotated one, else the one the camera geometry gives from the box bottom centre
(``docs/reconstructions.md#ground-distance``) when the clip's camera is calibrated, else unknown (NaN, never invented).
:func:`grow_boxes` widens every box by ``EvaluationSettings.gt_margin_px`` before matching
(``docs/metrics.md``, Matching).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np

from omnibench.clips.formats.object_table import FrameTable
from omnibench.clips.model import Clip, ClipInfo

if TYPE_CHECKING:
    import pandas as pd

    from omnibench.camera.fisheye import FisheyeCamera
    from omnibench.camera.ground import GroundGeometry
    from omnibench.camera.perspective import PinholeCamera

    #: A clip's ground model (:func:`omnibench.clips.camera.geometry_for`).
    GroundModel: TypeAlias = GroundGeometry | PinholeCamera | FisheyeCamera

#: Columns of the ground-truth table.
GT_COLUMNS = ("frame", "gt", "track_id", "object", "cls", "x", "y", "w", "h", "distance_m", "group_id", "ignore",
              "moving", "waiting_s", "ignore_rule", "angle_deg")


def scored_frames(info: ClipInfo, warmup_frames: int) -> tuple[int, int]:
    """Half-open range of frames scored: the evaluated range without the first ``warmup_frames`` of the clip."""
    start, stop = info.scored_range
    return max(start, warmup_frames), stop


def ground_truth_table(clip: Clip, image_size: tuple[int, int], frames: tuple[int, int]) -> pd.DataFrame:
    """Flatten the clip's ground truth of ``frames`` into a table in the ``image_size`` image.

    Parameters
    ----------
    clip : Clip
        The clip (ground truth in ``info.ref_size`` coordinates).
    image_size : tuple of int
        ``(width, height)`` of the detector's image.
    frames : tuple of int
        Half-open range of frames kept.

    Returns
    -------
    DataFrame
        Columns :data:`GT_COLUMNS`: ``gt`` is the index within the frame, ``object`` a
        clip-unique object key (the track id, or a fresh negative key per instance when
        the dataset has no identities), ``track_id`` -1 when unknown, ``group_id`` -1
        when none, ``distance_m`` NaN when unknown, ``moving`` 1.0 / 0.0 / NaN (moving,
        standing still, unknown: :mod:`omnibench.clips.motion`), ``waiting_s`` the seconds
        stood still so far (NaN when unknown), ``ignore_rule`` what an ignored object removes
        (``GroundTruthObject.ignore_rule``) and ``angle_deg`` the box rotation.
    """
    import pandas as pd

    ref_w, ref_h = clip.info.ref_size
    sx, sy = image_size[0] / ref_w, image_size[1] / ref_h
    geometry = geometry_at(clip.info, image_size)
    if isinstance(clip.ground_truth, FrameTable) and clip.ground_truth.geometry is None:
        table = _from_columns(clip.ground_truth, frames, (sx, sy), geometry)
        if table is not None:
            return table
    cols: dict[str, list[Any]] = {c: [] for c in GT_COLUMNS}
    anonymous = 0
    for f in sorted(k for k in clip.ground_truth if frames[0] <= k < frames[1]):
        for i, obj in enumerate(clip.ground_truth[f]):
            b = obj.box
            if obj.track_id is None:
                anonymous -= 1
                key, track = anonymous, -1
            else:
                key = track = int(obj.track_id)
            distance = obj.distance_m
            if distance is None and geometry is not None:
                distance = geometry.box_distance(b.scaled(sx, sy))
            cols["frame"].append(f)
            cols["gt"].append(i)
            cols["track_id"].append(track)
            cols["object"].append(key)
            cols["cls"].append(obj.cls)
            cols["x"].append(b.x)
            cols["y"].append(b.y)
            cols["w"].append(b.w)
            cols["h"].append(b.h)
            cols["distance_m"].append(math.nan if distance is None else distance)
            cols["group_id"].append(-1 if obj.group_id is None else obj.group_id)
            cols["ignore"].append(obj.ignore)
            cols["moving"].append(math.nan if obj.moving is None else float(obj.moving))
            cols["waiting_s"].append(math.nan if obj.waiting_s is None else float(obj.waiting_s))
            cols["ignore_rule"].append(obj.ignore_rule)
            cols["angle_deg"].append(obj.angle_deg)
    df = pd.DataFrame({
        "frame": np.asarray(cols["frame"], dtype=np.int64), "gt": np.asarray(cols["gt"], dtype=np.int64),
        "track_id": np.asarray(cols["track_id"], dtype=np.int64), "object": np.asarray(cols["object"], dtype=np.int64),
        "cls": np.asarray(cols["cls"], dtype=object),
        "x": np.asarray(cols["x"], dtype=float) * sx, "y": np.asarray(cols["y"], dtype=float) * sy,
        "w": np.asarray(cols["w"], dtype=float) * sx, "h": np.asarray(cols["h"], dtype=float) * sy,
        "distance_m": np.asarray(cols["distance_m"], dtype=float),
        "group_id": np.asarray(cols["group_id"], dtype=np.int64), "ignore": np.asarray(cols["ignore"], dtype=bool),
        "moving": np.asarray(cols["moving"], dtype=float), "waiting_s": np.asarray(cols["waiting_s"], dtype=float),
        "ignore_rule": np.asarray(cols["ignore_rule"], dtype=object),
        "angle_deg": np.asarray(cols["angle_deg"], dtype=float),
    })
    df.loc[~np.isfinite(df["distance_m"]), "distance_m"] = np.nan
    return df


def _from_columns(table: FrameTable, frames: tuple[int, int], scale: tuple[float, float],
                  geometry: GroundModel | None) -> pd.DataFrame | None:
    """:func:`ground_truth_table` of a column-held ground truth, the same table without building its objects;
    None when a distance must come from the camera (the object loop computes it box by box)."""
    import pandas as pd

    c = table.row_columns()
    inside = (c["frame"] >= frames[0]) & (c["frame"] < frames[1])
    kept: np.ndarray | slice = slice(None) if inside.all() else inside  # every row: views, not copies
    distance = c["distance_m"][kept]
    if geometry is not None and np.isnan(distance).any():
        return None
    frame = c["frame"][kept]
    first = np.r_[True, frame[1:] != frame[:-1]] if frame.size else np.zeros(0, bool)
    row = np.arange(frame.size)
    index = row - np.maximum.accumulate(np.where(first, row, 0)) if frame.size else row
    has_track = c["has_track"][kept]
    track = np.where(has_track, c["track_id"][kept], -1)
    anonymous = -np.cumsum(~has_track)
    x, y, w, h = c["box"][:, kept]
    group = c["group_id"][kept]
    df = pd.DataFrame({
        "frame": frame.astype(np.int64), "gt": index.astype(np.int64), "track_id": track.astype(np.int64),
        "object": np.where(has_track, track, anonymous).astype(np.int64), "cls": c["cls"][kept],
        "x": x * scale[0], "y": y * scale[1], "w": w * scale[0], "h": h * scale[1],
        "distance_m": distance.astype(float), "group_id": np.where(np.isnan(group), -1, group).astype(np.int64),
        "ignore": c["ignore"][kept].astype(bool), "moving": c["moving"][kept].astype(float),
        "waiting_s": c["waiting_s"][kept].astype(float), "ignore_rule": c["ignore_rule"][kept],
        "angle_deg": c["angle_deg"][kept].astype(float),
    }, copy=False)  # every column is a fresh array: no second copy
    df.loc[~np.isfinite(df["distance_m"]), "distance_m"] = np.nan
    return df


def geometry_at(info: ClipInfo, image_size: tuple[int, int]) -> GroundModel | None:
    """The clip's ground model at ``image_size`` (``omnibench.clips.camera``), or None."""
    try:
        from omnibench.clips.camera import geometry_for
    except ImportError:  # camera geometry not installed in this build: distances stay unknown
        return None
    return geometry_for(info, image_size)


def grow_boxes(gt: pd.DataFrame, margin_px: float, image_size: tuple[int, int], periodic: bool) -> pd.DataFrame:
    """The ground-truth table with every box grown by ``margin_px`` on each side (``gt_margin_px``).

    Annotated boxes are tight around the object, while a foreground blob also covers its
    shadow and a halo of a few pixels ([P] Sec. V-A): the margin forgives that offset for every
    matching rule (``docs/metrics.md``, Matching). Rules, in the pixels of ``image_size``:

    * vertically a box is clipped to the image ``[0, H]``, never below its annotated extent;
    * on a periodic (ERP) image the box stays periodic: its left edge is wrapped into ``[0, W)``
      (``omnibench.camera.seam``'s convention, ``x + w`` may exceed ``W``) and its width is at
      most ``W``; on other images it is clipped to ``[0, W]`` like vertically;
    * a rotated box (``angle_deg`` not 0) grows in its own axes about its centre, unclipped;
    * ``distance_m`` and every other column are unchanged (distances were computed from the
      annotated box).

    Parameters
    ----------
    gt : DataFrame
        Ground-truth table (:func:`ground_truth_table`).
    margin_px : float
        Pixels added on each side (0 returns ``gt`` itself).
    image_size : tuple of int
        ``(width, height)`` of the image the boxes are in.
    periodic : bool
        True when x wraps at the width (ERP).

    Returns
    -------
    DataFrame
    """
    if margin_px <= 0 or gt.empty:
        return gt
    width, height = float(image_size[0]), float(image_size[1])
    x, y, w, h = (gt[c].to_numpy(float) for c in ("x", "y", "w", "h"))
    turned = gt["angle_deg"].to_numpy(float) != 0
    top = np.minimum(y, np.maximum(0.0, y - margin_px))
    bottom = np.maximum(y + h, np.minimum(height, y + h + margin_px))
    if periodic:
        new_w = np.minimum(w + 2.0 * margin_px, np.maximum(w, width))
        new_x = np.mod(x + w / 2.0 - new_w / 2.0, width)
    else:
        left = np.minimum(x, np.maximum(0.0, x - margin_px))
        right = np.maximum(x + w, np.minimum(width, x + w + margin_px))
        new_x, new_w = left, right - left
    new_y, new_h = top, bottom - top
    new_x = np.where(turned, x - margin_px, new_x)
    if periodic:
        new_x = np.mod(new_x, width)
        new_x = np.where(new_x >= width, 0.0, new_x)  # a tiny negative wraps to W through rounding
    new_w = np.where(turned, w + 2.0 * margin_px, new_w)
    new_y = np.where(turned, y - margin_px, new_y)
    new_h = np.where(turned, h + 2.0 * margin_px, new_h)
    return gt.assign(x=new_x, y=new_y, w=new_w, h=new_h)
