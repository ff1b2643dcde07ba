"""[S2]'s per-object track success ([S2] Sec. IV-B, its four tables; ``docs/s2.md``, Track success).

[S2] counts, per video, the moving objects tracked successfully and those that failed, without saying
what success is. RECON: the objects are the ground-truth vehicles ([S2] tracks road vehicles) seen moving in
at least :data:`MIN_FRAMES` scored frames (a frame where the vehicle stands still is not part of the
life of a *moving* object; unknown motion counts as moving); in each of those frames an object is followed by the live track
whose estimated position lies in its box (the one nearest the box centre when several do); the object is
tracked successfully when one track follows it in at least :data:`SUCCESS_SHARE` of the frames it is
seen (most of its visible life, so a switch of track halfway through fails it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

#: Fewest scored frames in which an object must be seen to count (RECON).
MIN_FRAMES = 10
#: Share of its seen frames one track must follow an object in for a success (RECON).
SUCCESS_SHARE = 0.5
#: The class whose objects are counted ([S2] Sec. III-C: road vehicles).
COUNTED_CLASS = "vehicle"


@dataclass(frozen=True, slots=True)
class TrackSuccess:
    """One clip's count: objects tracked successfully and objects that failed."""

    success: int
    fail: int

    @property
    def total(self) -> int:
        """Objects counted."""
        return self.success + self.fail


def _inside(px: np.ndarray, py: np.ndarray, x: float, y: float, w: float, h: float,
            width: float | None) -> np.ndarray:
    dx = px - x
    if width is not None:
        dx = np.mod(dx, width)
    inside: np.ndarray = (dx >= 0) & (dx <= w) & (py >= y) & (py <= y + h)
    return inside


def track_success(gt: pd.DataFrame, tracks: pd.DataFrame, width: float | None, *,
                  min_frames: int = MIN_FRAMES, share: float = SUCCESS_SHARE) -> TrackSuccess:
    """Count the clip's objects tracked successfully (module docstring).

    Parameters
    ----------
    gt : DataFrame
        Ground truth of the scored frames at the processing size
        (:func:`omnibench.evaluation.ground_truth.ground_truth_table`).
    tracks : DataFrame
        The tracker's table (``omnibench.records.TRACK_COLUMNS``), scored frames only or all of them.
    width : float or None
        Image width when x wraps (ERP).
    min_frames : int
        Fewest frames an object must be seen in to count.
    share : float
        Share of those frames one track must follow it in.
    """
    counted = gt[(gt["cls"] == COUNTED_CLASS) & ~gt["ignore"].astype(bool) & (gt["moving"] != 0.0)]
    by_frame: dict[int, pd.DataFrame] = {}
    if len(tracks):
        for f, t in tracks.groupby("frame"):
            by_frame[int(str(f))] = t
    success = fail = 0
    for _, obj in counted.groupby("object"):
        if len(obj) < min_frames:
            continue
        followers: list[int] = []
        for f, x, y, w, h in zip(obj["frame"], obj["x"], obj["y"], obj["w"], obj["h"], strict=True):
            live = by_frame.get(int(f))
            if live is None:
                continue
            px, py = live["est_x"].to_numpy(float), live["est_y"].to_numpy(float)
            inside = _inside(px, py, float(x), float(y), float(w), float(h), width)
            if not inside.any():
                continue
            cx, cy = float(x) + float(w) / 2, float(y) + float(h) / 2
            dx = px[inside] - cx
            if width is not None:
                dx = (dx + width / 2) % width - width / 2
            nearest = int(np.argmin(dx ** 2 + (py[inside] - cy) ** 2))
            followers.append(int(live["track_id"].to_numpy()[inside][nearest]))
        best = max(np.unique(np.array(followers), return_counts=True)[1], default=0) if followers else 0
        if best >= share * len(obj):
            success += 1
        else:
            fail += 1
    return TrackSuccess(success, fail)
