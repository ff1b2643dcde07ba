"""Fast construction of ground truth from a column table (the native format's object rows).

A long clip has millions of object rows (110 min x 15 fps x 30 objects is about 3 million),
so the native reader validates whole columns with numpy and builds the objects with
``map`` instead of checking row by row. :func:`objects_from_columns` applies the same
invariants as :class:`~omnibench.clips.groundtruth.GroundTruthBuilder` (frame range,
finite non-negative boxes, canonical classes, visibility in ``[0, 1]``, non-negative
distances, one track id per frame, ERP ``x`` wrapped into ``[0, W)``) and returns None
when any row breaks one; the caller then re-reads row by row to name the offending row.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from omnibench.camera.seam import Box
from omnibench.clips.model import CANONICAL_CLASSES, GroundTruthObject

_BOX = ("x", "y", "w", "h")
_FULL = ("full_x", "full_y", "full_w", "full_h")


def objects_from_columns(columns: Mapping[str, Sequence[Any]], defaults: Mapping[str, Any], num_frames: int,
                         periodic_width: float | None) -> dict[int, tuple[GroundTruthObject, ...]] | None:
    """Objects per frame from columns of equal length, or None if a row is invalid.

    Parameters
    ----------
    columns : mapping of str to sequence
        ``frame, track_id, cls, x, y, w, h`` and any optional native columns; None = null.
    defaults : mapping
        Value of each optional column that is absent.
    num_frames : int
        Frames of the clip.
    periodic_width : float or None
        ERP width for wrapping ``x``; None for perspective clips.
    """
    n = len(columns["frame"])
    if n == 0:
        return {}
    try:
        frame = np.asarray(columns["frame"], dtype=float)
        track = np.asarray(columns["track_id"], dtype=float)  # None -> NaN
        box = np.stack([np.asarray(columns[c], dtype=float) for c in _BOX])
        numeric = {c: np.asarray(columns[c], dtype=float) for c in ("distance_m", "visibility", "group_id",
                                                                     "ground_x", "ground_z", *_FULL) if c in columns}
    except (TypeError, ValueError):
        return None
    if not (np.all(np.isfinite(frame)) and np.all(frame == np.round(frame)) and frame.min() >= 0
            and frame.max() < num_frames):
        return None
    if not (np.all(np.isfinite(box)) and np.all(box[2:] >= 0)):
        return None
    has_id = np.isfinite(track)
    if not np.all(track[has_id] == np.round(track[has_id])) or np.any(np.isinf(track)):
        return None
    try:
        if not set(columns["cls"]) <= set(CANONICAL_CLASSES):
            return None
    except TypeError:  # an unhashable class value
        return None
    if not _optional_ok(numeric):
        return None
    f = frame.astype(np.int64)
    if _has_duplicate_ids(f[has_id], track[has_id].astype(np.int64)):
        return None
    if periodic_width is not None:
        box[0] = np.where((box[0] < 0) | (box[0] >= periodic_width), np.mod(box[0], periodic_width), box[0])
    return _build(columns, defaults, f, track, box, numeric, n)


def _optional_ok(numeric: Mapping[str, np.ndarray]) -> bool:
    d = numeric.get("distance_m")
    if d is not None and not np.all(np.isnan(d) | (np.isfinite(d) & (d >= 0))):
        return False
    v = numeric.get("visibility")
    if v is not None and not np.all((v >= 0) & (v <= 1)):
        return False
    g = numeric.get("group_id")
    if g is not None and not np.all(np.isnan(g) | (g == np.round(g))):
        return False
    full = [numeric[c] for c in _FULL if c in numeric]
    if full and len(full) == 4:
        fb = np.stack(full)
        present = ~np.isnan(fb).any(axis=0)
        if not (np.all(np.isfinite(fb[:, present])) and np.all(fb[2:, present] >= 0)):
            return False
    return True


def _has_duplicate_ids(frames: np.ndarray, ids: np.ndarray) -> bool:
    if frames.size < 2:
        return False
    order = np.lexsort((ids, frames))
    fs, ts = frames[order], ids[order]
    return bool(np.any((fs[1:] == fs[:-1]) & (ts[1:] == ts[:-1])))


def _build(columns, defaults, frame, track, box, numeric, n) -> dict[int, tuple[GroundTruthObject, ...]]:
    def column(name: str) -> list[Any]:
        return list(columns[name]) if name in columns else [defaults[name]] * n

    tracks = [None if t != t else int(t) for t in track.tolist()]  # NaN != NaN
    boxes = list(map(Box, *box.tolist()))
    distance = [None if v is None else float(v) for v in column("distance_m")]
    gx, gz = column("ground_x"), column("ground_z")
    ground = [None if a is None or b is None else (float(a), float(b)) for a, b in zip(gx, gz, strict=True)]
    visibility = [float(v) for v in column("visibility")]
    group = [None if v is None else int(v) for v in column("group_id")]
    ignore = [bool(v) for v in column("ignore")]
    subclass = [None if v is None else str(v) for v in column("subclass")]
    if all(c in columns for c in _FULL):
        full = [None if any(v is None for v in vals) else Box(*map(float, vals))
                for vals in zip(*(columns[c] for c in _FULL), strict=True)]
    else:
        full = [None] * n
    objects = list(map(GroundTruthObject, tracks, map(str, columns["cls"]), boxes, distance, ground, visibility,
                       group, ignore, subclass, full))
    order = np.argsort(frame, kind="stable")
    sorted_frames = frame[order]
    starts = np.flatnonzero(np.r_[True, sorted_frames[1:] != sorted_frames[:-1]])
    stops = np.r_[starts[1:], n]
    idx = order.tolist()
    return {int(sorted_frames[a]): tuple(objects[i] for i in idx[a:b]) for a, b in zip(starts, stops, strict=True)}
