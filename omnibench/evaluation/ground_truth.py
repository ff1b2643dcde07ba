"""The ground truth of a clip as one flat table in the detector's image (spec ``algorithms.md`` §7.1).

Boxes are scaled from the clip's reference frame (``ClipInfo.ref_size``) to the image the
detector worked in (``Box.scaled``); only scored frames are kept (the clip's evaluated
range, minus the background-learning warm-up, RECON). The ground distance of an object
is the annotated one, else the one the camera geometry gives from the box bottom centre
(spec §4.5) when the clip's camera is calibrated, else unknown (NaN, never invented).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from omnibench.clips.model import Clip, ClipInfo

if TYPE_CHECKING:
    import pandas as pd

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
    cols: dict[str, list] = {c: [] for c in GT_COLUMNS}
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


def geometry_at(info: ClipInfo, image_size: tuple[int, int]):
    """The clip's ground model at ``image_size`` (``omnibench.clips.camera``), or None."""
    try:
        from omnibench.clips.camera import geometry_for
    except ImportError:  # camera geometry not installed in this build: distances stay unknown
        return None
    return geometry_for(info, image_size)
