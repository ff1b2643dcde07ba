"""Fast construction of ground truth from a column table (the native format's object rows).

A long clip has millions of object rows (110 min x 15 fps x 30 objects is about 3 million),
so the native reader validates whole columns with numpy instead of checking row by row,
and keeps them as columns (:class:`FrameTable`): a frame's objects are built when looked up. :func:`objects_from_columns` applies the same
invariants as :class:`~omnibench.clips.groundtruth.GroundTruthBuilder` (frame range,
finite non-negative boxes within :data:`~omnibench.clips.limits.MAX_BOX_PX`, canonical classes, visibility in
``[0, 1]``, non-negative distances, track ids in ``0 .. 2**63-1`` kept exact (an ``int64`` column beside a
mask of the rows that have one, never a float), one track id per frame, ERP ``x`` wrapped into ``[0, W)``; motion state true,
false or null, waiting times non-negative) and returns None
when any row breaks one; the caller then re-reads row by row to name the offending row.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from omnibench.camera.seam import Box
from omnibench.clips.limits import MAX_BOX_PX
from omnibench.clips.model import CANONICAL_CLASSES, IGNORE_RULES, GroundTruthObject

_BOX = ("x", "y", "w", "h")
_FULL = ("full_x", "full_y", "full_w", "full_h")
_VELOCITY = ("velocity_x", "velocity_z")


def objects_from_columns(columns: Mapping[str, Sequence[Any]], defaults: Mapping[str, Any], num_frames: int,
                         periodic_width: float | None) -> FrameTable | dict | None:
    """Objects per frame (a :class:`FrameTable`) from columns of equal length, or None if a row is invalid.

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
        ids = _track_ids(columns["track_id"])
        box = np.stack([np.asarray(columns[c], dtype=float) for c in _BOX])
        numeric = {c: np.asarray(columns[c], dtype=float) for c in ("distance_m", "visibility", "group_id",
                                                                     "ground_x", "ground_z", *_FULL, *_VELOCITY,
                                                                     "moving", "waiting_s", "angle_deg")
                   if c in columns}
    except (TypeError, ValueError):
        return None
    if not (np.all(np.isfinite(frame)) and np.all(frame == np.round(frame)) and frame.min() >= 0
            and frame.max() < num_frames):
        return None
    if not (np.all(np.isfinite(box)) and np.all(box[2:] >= 0) and np.all(np.abs(box) <= MAX_BOX_PX)):
        return None
    if ids is None:
        return None
    track, has_id = ids
    try:
        if not set(columns["cls"]) <= set(CANONICAL_CLASSES):
            return None
        if "ignore_rule" in columns and not set(columns["ignore_rule"]) <= set(IGNORE_RULES):
            return None
    except TypeError:  # an unhashable class value
        return None
    if not _optional_ok(numeric):
        return None
    f = frame.astype(np.int64)
    if has_duplicate_ids(f[has_id], track[has_id]):
        return None
    if periodic_width is not None:
        box[0] = np.where((box[0] < 0) | (box[0] >= periodic_width), np.mod(box[0], periodic_width), box[0])
    return _build(columns, defaults, f, (track, has_id), box, numeric, n)


#: Integers a float holds exactly (ids at or past it are read from the values themselves).
_EXACT_IN_FLOAT = 2**53


def _track_ids(values: Sequence[Any]) -> tuple[np.ndarray, np.ndarray] | None:
    """``(ids, has_id)``: the track ids as ``int64`` (0 where none) and which rows have one; None when a value is
    not an integer in ``0 .. 2**63-1`` (the caller then names the row).

    ``values`` are the column as read: Python numbers and None (JSON rows), or a numpy array (Parquet; an
    integer array is exact, a float one has NaN for nulls, an object array holds Python ints and None).
    """
    array = np.asarray(values)
    if array.dtype.kind in "iu":
        ids = array.astype(np.int64)
        if array.size and (array.min() < 0 or (array.dtype.kind == "u" and array.max() > 2**63 - 1)):
            return None
        return ids, np.ones(array.size, bool)
    as_float = np.asarray(values, dtype=float)  # None -> NaN; raises on text, caught by the caller
    has_id = ~np.isnan(as_float)
    given = as_float[has_id]
    if not (np.all(np.isfinite(given)) and np.all(given == np.round(given)) and np.all(given >= 0)):
        return None
    ids = np.zeros(as_float.size, np.int64)
    if given.size and given.max() >= _EXACT_IN_FLOAT:  # read the large ones exactly from the values
        try:
            ids[has_id] = [int(v) for v, h in zip(array.tolist(), has_id.tolist(), strict=True) if h]
        except OverflowError:  # past 64 bits
            return None
    else:
        ids[has_id] = given.astype(np.int64)
    return ids, has_id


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
    m = numeric.get("moving")
    if m is not None and not np.all(np.isnan(m) | (m == 0) | (m == 1)):
        return False
    a = numeric.get("angle_deg")
    if a is not None and not np.all(np.isfinite(a)):
        return False
    w = numeric.get("waiting_s")
    if w is not None and not np.all(np.isnan(w) | (np.isfinite(w) & (w >= 0))):
        return False
    full = [numeric[c] for c in _FULL if c in numeric]
    if full and len(full) == 4:
        fb = np.stack(full)
        present = ~np.isnan(fb).any(axis=0)
        if not (np.all(np.isfinite(fb[:, present])) and np.all(fb[2:, present] >= 0)):
            return False
    return True


def has_duplicate_ids(frames: np.ndarray, ids: np.ndarray) -> bool:
    if frames.size < 2:
        return False
    order = np.lexsort((ids, frames))
    fs, ts = frames[order], ids[order]
    return bool(np.any((fs[1:] == fs[:-1]) & (ts[1:] == ts[:-1])))


def frame_table(frame: np.ndarray, track_id: np.ndarray, has_track: np.ndarray, box: np.ndarray,
                classes: Sequence[str], *, visibility: np.ndarray, ignore: np.ndarray,
                ignore_rule: Sequence[str]) -> FrameTable:
    """A :class:`FrameTable` from rows a reader has already validated (the invariants of
    :func:`objects_from_columns`; ``x`` already wrapped on ERP clips), rows of a frame in their given order.

    Parameters
    ----------
    frame, track_id, has_track : ndarray
        0-based frame, exact ``int64`` id (any value where ``has_track`` is false) and whether the row has one.
    box : ndarray, shape (4, n)
        ``x, y, w, h`` rows.
    classes, ignore_rule : sequence of str
        Canonical class and ignore rule of each row.
    visibility, ignore : ndarray
        Visible fraction in ``[0, 1]`` and the ignore flag of each row; every other column is absent.
    """
    n = int(np.asarray(frame).size)
    frame = np.asarray(frame, np.int64)
    ordered = bool(np.all(frame[1:] >= frame[:-1]))
    order = slice(None) if ordered else np.argsort(frame, kind="stable")
    cls_code = {c: i for i, c in enumerate(CANONICAL_CLASSES)}
    rule_code = {r: i for i, r in enumerate(IGNORE_RULES)}
    cls, rules = _codes(classes, cls_code), _codes(ignore_rule, rule_code)
    nan = np.broadcast_to(np.nan, (n,))  # the columns MOTChallenge rows never have: no memory per row
    table = {
        "track_id": np.asarray(track_id, np.int64)[order], "has_track": np.asarray(has_track, bool)[order],
        "box": np.asarray(box, dtype=float)[:, order], "cls": cls[order], "distance_m": nan, "ground_x": nan,
        "ground_z": nan, "visibility": np.asarray(visibility, dtype=float)[order], "group_id": nan,
        "ignore": np.asarray(ignore, bool)[order], "subclass": np.broadcast_to(np.array(None, dtype=object), (n,)),
        "full": np.broadcast_to(np.nan, (4, n)), "velocity_x": nan, "velocity_z": nan, "moving": nan,
        "waiting_s": nan, "ignore_rule": rules[order], "angle_deg": np.broadcast_to(0.0, (n,)),
    }
    sorted_frames = frame[order]
    if n == 0:
        return FrameTable(table, {})
    starts = np.flatnonzero(np.r_[True, sorted_frames[1:] != sorted_frames[:-1]])
    stops = np.r_[starts[1:], n]
    return FrameTable(table, {int(f): (int(a), int(b)) for f, a, b in zip(sorted_frames[starts].tolist(),
                                                                         starts.tolist(), stops.tolist(), strict=True)})


def _codes(labels: Sequence[str], code_of: Mapping[str, int]) -> np.ndarray:
    """The ``int8`` code of every label (hashed once per distinct label: sorting millions of strings takes seconds)."""
    import pandas as pd

    index, distinct = pd.factorize(np.asarray(labels, dtype=object).reshape(-1))
    return np.array([code_of[v] for v in distinct.tolist()], dtype=np.int8)[index]


class FrameTable(Mapping[int, tuple[GroundTruthObject, ...]]):
    """Ground truth per frame held as columns; a frame's objects are built when it is looked up.

    Holding a 3-million-row clip as numpy columns takes a fraction of the memory of 3 million
    objects, and opening the clip does not wait for them to be built. It behaves as the
    ``Mapping[int, tuple[GroundTruthObject, ...]]`` of :attr:`Clip.ground_truth` (frames
    without objects are absent), and is immutable.

    Parameters
    ----------
    columns : mapping of str to array
        Validated columns sorted by frame (stable), ``x`` already wrapped for ERP.
    starts : dict of int to (int, int)
        Row range ``[start, stop)`` of each frame with objects.
    geometry : object, optional
        Ground model with ``box_distance(box)`` filling unknown distances (``docs/reconstructions.md#ground-distance``).
    """

    def __init__(self, columns: Mapping[str, np.ndarray], starts: dict[int, tuple[int, int]], geometry=None) -> None:
        self._c = columns
        self._starts = starts
        self.geometry = geometry

    def with_geometry(self, geometry) -> FrameTable:
        """The same table, unknown distances filled from ``geometry`` on lookup."""
        return FrameTable(self._c, self._starts, geometry)

    def __getitem__(self, frame: int) -> tuple[GroundTruthObject, ...]:
        a, b = self._starts[frame]
        c = self._c
        tracks = [t if h else None for t, h in zip(c["track_id"][a:b].tolist(), c["has_track"][a:b].tolist(),
                                                   strict=True)]
        boxes = list(map(Box, *c["box"][:, a:b].tolist()))
        distance = [None if d != d else d for d in c["distance_m"][a:b].tolist()]
        if self.geometry is not None:
            distance = [_distance(self.geometry, box) if d is None else d for d, box in zip(distance, boxes, strict=True)]
        ground = [None if x != x or z != z else (x, z) for x, z in zip(c["ground_x"][a:b].tolist(),
                                                                       c["ground_z"][a:b].tolist(), strict=True)]
        group = [None if g != g else int(g) for g in c["group_id"][a:b].tolist()]
        full = [None if v[0] != v[0] else Box(*v) for v in c["full"][:, a:b].T.tolist()]
        velocity = [None if x != x or z != z else (x, z) for x, z in zip(c["velocity_x"][a:b].tolist(),
                                                                         c["velocity_z"][a:b].tolist(), strict=True)]
        moving = [None if m != m else m == 1.0 for m in c["moving"][a:b].tolist()]
        waiting = [None if w != w else w for w in c["waiting_s"][a:b].tolist()]
        return tuple(map(GroundTruthObject, tracks, [CANONICAL_CLASSES[k] for k in c["cls"][a:b].tolist()], boxes,
                         distance, ground, c["visibility"][a:b].tolist(), group, c["ignore"][a:b].tolist(),
                         c["subclass"][a:b].tolist(), full, velocity, moving, waiting,
                         [IGNORE_RULES[k] for k in c["ignore_rule"][a:b].tolist()], c["angle_deg"][a:b].tolist()))

    def __iter__(self):
        return iter(self._starts)

    def __len__(self) -> int:
        return len(self._starts)

    def __contains__(self, frame: object) -> bool:
        return frame in self._starts

    @property
    def has_motion_state(self) -> bool:
        """True when some row carries a motion state (``moving`` not null)."""
        return bool(np.any(~np.isnan(self._c["moving"])))

    def row_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Frame, track id (``int64``, exact), whether the row has a track id, and box ``(n, 4)`` of every row,
        in table order."""
        frames = np.empty(self.num_objects, np.int64)
        for frame, (a, b) in self._starts.items():
            frames[a:b] = frame
        return frames, self._c["track_id"], self._c["has_track"], self._c["box"].T

    def row_columns(self) -> dict[str, np.ndarray]:
        """Every row in table order (by frame, a frame's rows in their order), as the values its objects hold.

        Keys ``frame``, ``track_id`` (``int64``; any value where ``has_track`` is false), ``has_track``, ``box``
        (shape ``(4, n)``), ``cls`` and ``ignore_rule`` (str), ``distance_m``, ``group_id``, ``moving`` (1/0)
        and ``waiting_s`` (NaN where the object has None), ``visibility``, ``ignore``, ``angle_deg``. Distances
        are the stored ones: the ones :attr:`geometry` fills on lookup are not (the caller checks it is None).
        """
        frames, track_ids, has_track, _ = self.row_arrays()
        c = self._c
        return {"frame": frames, "track_id": track_ids, "has_track": has_track, "box": c["box"],
                "cls": np.asarray(CANONICAL_CLASSES, dtype=object)[c["cls"]], "distance_m": c["distance_m"],
                "group_id": c["group_id"], "ignore": c["ignore"], "moving": c["moving"], "waiting_s": c["waiting_s"],
                "ignore_rule": np.asarray(IGNORE_RULES, dtype=object)[c["ignore_rule"]],
                "visibility": c["visibility"], "angle_deg": c["angle_deg"]}

    def with_motion_state(self, moving: np.ndarray, waiting_s: np.ndarray) -> FrameTable:
        """The same table with the ``moving`` (1/0/NaN) and ``waiting_s`` columns replaced (rows in table order)."""
        return FrameTable({**self._c, "moving": moving, "waiting_s": waiting_s}, self._starts, self.geometry)

    @property
    def num_objects(self) -> int:
        """Object rows in the table."""
        return int(self._c["track_id"].size)


def _distance(geometry, box: Box) -> float | None:
    d = geometry.box_distance(box)
    return None if d is None or not np.isfinite(d) else float(d)


def _build(columns, defaults, frame, tracks, box, numeric, n) -> FrameTable:
    def floats(name: str) -> np.ndarray:
        if name in numeric:
            return numeric[name]
        value = defaults.get(name)
        return np.full(n, np.nan if value is None else float(value))

    order = np.argsort(frame, kind="stable")
    cls_code = {c: i for i, c in enumerate(CANONICAL_CLASSES)}
    full = np.stack([floats(c) for c in _FULL]) if all(c in columns for c in _FULL) else np.full((4, n), np.nan)
    full[:, np.isnan(full).any(axis=0)] = np.nan  # a full box needs all four values
    subclass = np.asarray([None if v is None else str(v) for v in columns["subclass"]], dtype=object) \
        if "subclass" in columns else np.full(n, None, dtype=object)
    ignore = np.asarray([bool(v) for v in columns["ignore"]]) if "ignore" in columns else np.zeros(n, bool)
    rule_code = {r: i for i, r in enumerate(IGNORE_RULES)}
    rules = np.fromiter((rule_code[v] for v in columns["ignore_rule"]), dtype=np.int8, count=n) \
        if "ignore_rule" in columns else np.full(n, rule_code[defaults.get("ignore_rule", "region")], np.int8)
    track, has_track = tracks
    table = {
        "track_id": track[order], "has_track": has_track[order], "box": box[:, order],
        "cls": np.fromiter((cls_code[v] for v in columns["cls"]), dtype=np.int8, count=n)[order],
        "distance_m": floats("distance_m")[order], "ground_x": floats("ground_x")[order],
        "ground_z": floats("ground_z")[order], "visibility": floats("visibility")[order],
        "group_id": floats("group_id")[order], "ignore": ignore[order], "subclass": subclass[order],
        "full": full[:, order], "velocity_x": floats("velocity_x")[order], "velocity_z": floats("velocity_z")[order],
        "moving": floats("moving")[order], "waiting_s": floats("waiting_s")[order], "ignore_rule": rules[order],
        "angle_deg": floats("angle_deg")[order],
    }
    sorted_frames = frame[order]
    starts = np.flatnonzero(np.r_[True, sorted_frames[1:] != sorted_frames[:-1]])
    stops = np.r_[starts[1:], n]
    return FrameTable(table, {int(sorted_frames[a]): (int(a), int(b)) for a, b in zip(starts, stops, strict=True)})
