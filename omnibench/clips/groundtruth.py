"""Checked assembly of per-frame ground truth, shared by every annotation reader.

Every reader turns its rows into :class:`~omnibench.clips.model.GroundTruthObject` values
and hands them to a :class:`GroundTruthBuilder`, which enforces the invariants of the
clip model (``docs/formats.md``; ``docs/internals.md`` "Conventions"):

* the frame index lies in ``[0, num_frames)``;
* the box is finite with non-negative width and height, no coordinate or size past
  :data:`~omnibench.clips.limits.MAX_BOX_PX`;
* a track id lies in ``0 .. 2**63-1`` (:mod:`omnibench.clips.limits`);
* the class is canonical (:data:`~omnibench.clips.model.CANONICAL_CLASSES`);
* a track id appears at most once per frame (or, with ``duplicate_ids="drop"``, every row
  of an id that appears twice in a frame is taken out of scoring: kept as an ignore region,
  neither a miss nor a false positive, counted in one warning, ``docs/formats.md``; real fisheye samples
  have such faults);
* when the reader knows the annotated image size, the box overlaps the image (a box
  entirely outside it is an annotation error; a box cut by the border is fine);
* ERP boxes keep their whole width: ``x`` is wrapped into ``[0, W)`` and ``x + w`` may
  exceed ``W`` (periodic convention of :mod:`omnibench.camera.seam`), never cut.

A violation raises :class:`~omnibench.errors.OmnibenchError` with the *where* the reader
gave for that row (``gt.txt:12``, ``annotations.xml:40``, ``clip.omnibench.json: objects.rows[7]``).
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import replace
from typing import Literal

import numpy as np

from omnibench.camera.seam import Box
from omnibench.clips.limits import MAX_BOX_PX, box_too_large, check_track_id
from omnibench.clips.model import CANONICAL_CLASSES, GroundTruthObject
from omnibench.errors import OmnibenchError

#: What a reader does with a track id that appears twice in one frame (manifest key ``duplicate_ids``).
DuplicateIds = Literal["error", "drop"]
DUPLICATE_ID_POLICIES: tuple[str, ...] = ("error", "drop")
#: How to get past the refusal (named in its message).
DUPLICATE_HINT = ("set duplicate_ids: drop in the clip's manifest, or clips add --duplicate-ids drop, to take such "
                  "rows out of scoring with a warning")


class GroundTruthBuilder:
    """Collects validated objects frame by frame.

    Parameters
    ----------
    num_frames : int or None
        Frames of the clip; None skips the range check (the reader checks later).
    periodic_width : float or None
        Width ``W`` of the periodic (ERP) reference frame; None for perspective clips.
    image_size : tuple of int, optional
        ``(width, height)`` of the annotated images; boxes must overlap them.
    duplicate_ids : {"error", "drop"}
        A track id twice in one frame: refused, or its rows of that frame taken out of
        scoring (module docstring; :meth:`warnings` says how many).
    """

    def __init__(self, num_frames: int | None, periodic_width: float | None,
                 image_size: tuple[int, int] | None = None, duplicate_ids: DuplicateIds = "error") -> None:
        if duplicate_ids not in DUPLICATE_ID_POLICIES:
            raise ValueError(f"duplicate_ids must be one of {DUPLICATE_ID_POLICIES}, not {duplicate_ids!r}")
        self.num_frames = num_frames
        self.periodic_width = periodic_width
        self.image_size = image_size
        self.duplicate_ids = duplicate_ids
        self._frames: dict[int, list[GroundTruthObject]] = defaultdict(list)
        self._ids: dict[int, set[int]] = defaultdict(set)
        self._duplicates: dict[int, set[int]] = defaultdict(set)
        self._first_duplicate = ""

    def add(self, frame: int, obj: GroundTruthObject, where: str) -> None:
        """Validate ``obj`` and append it to ``frame``.

        Raises
        ------
        OmnibenchError
            At ``where`` for a frame out of range, a non-finite or negative box, a
            non-canonical class, or a track id already present in the frame (unless
            ``duplicate_ids`` is ``drop``).
        """
        if self.num_frames is not None and not 0 <= frame < self.num_frames:
            raise OmnibenchError(where, f"frame {frame + 1} is outside the clip (frames 1..{self.num_frames})")
        check_box(obj.box, where)
        if self.image_size is not None and outside_image(
                obj.box.x, obj.box.y, obj.box.w, obj.box.h, self.image_size, self.periodic_width is not None):
            raise OmnibenchError(where, f"box {obj.box.as_tuple()} lies entirely outside the "
                                 f"{self.image_size[0]}x{self.image_size[1]} image")
        if obj.full_box is not None:
            check_box(obj.full_box, where, "full box")
        if obj.cls not in CANONICAL_CLASSES:
            raise OmnibenchError(where, f"class {obj.cls!r} is not canonical (one of {', '.join(CANONICAL_CLASSES)})")
        if obj.distance_m is not None and not (math.isfinite(obj.distance_m) and obj.distance_m >= 0):
            raise OmnibenchError(where, f"distance {obj.distance_m!r} m must be finite and non-negative")
        if not math.isfinite(obj.angle_deg):
            raise OmnibenchError(where, f"box angle {obj.angle_deg!r} is not finite")
        if not 0.0 <= obj.visibility <= 1.0:
            raise OmnibenchError(where, f"visibility {obj.visibility!r} outside [0, 1]")
        if obj.waiting_s is not None and not (math.isfinite(obj.waiting_s) and obj.waiting_s >= 0):
            raise OmnibenchError(where, f"waiting time {obj.waiting_s!r} s must be finite and non-negative")
        if obj.track_id is not None:
            check_track_id(obj.track_id, where)
            if obj.track_id in self._ids[frame]:
                if self.duplicate_ids == "error":
                    raise OmnibenchError(where, f"duplicate track id {obj.track_id} in frame {frame + 1} ({DUPLICATE_HINT})")
                self._duplicates[frame].add(obj.track_id)
                self._first_duplicate = self._first_duplicate or f"{where}: track id {obj.track_id}"
            self._ids[frame].add(obj.track_id)
        if self.periodic_width is not None and not 0 <= obj.box.x < self.periodic_width:
            obj = _with_box(obj, obj.box.normalised(self.periodic_width))
        self._frames[frame].append(obj)

    def build(self) -> dict[int, tuple[GroundTruthObject, ...]]:
        """The objects per frame, frames in increasing order (duplicated ids as ignore regions when dropped)."""
        out = {}
        for f in sorted(self._frames):
            dup = self._duplicates.get(f)
            objs = self._frames[f] if not dup else [_dropped(o) if o.track_id in dup else o for o in self._frames[f]]
            if objs:
                out[f] = tuple(objs)
        return out

    def warnings(self, source: str) -> tuple[str, ...]:
        """One line on the rows dropped for duplicated track ids (none when nothing was dropped)."""
        if not self._duplicates:
            return ()
        rows = sum(1 for f, ids in self._duplicates.items() for o in self._frames[f] if o.track_id in ids)
        frames = len(self._duplicates)
        return (f"{source}: duplicate_ids: drop: {rows} rows in {frames} frame{'' if frames == 1 else 's'} where a "
                f"track id appears more than once in the frame were taken out of scoring (kept as ignore regions; "
                f"first at {self._first_duplicate})",)


def check_box(box: Box, where: str, what: str = "box") -> None:
    """Raise at ``where`` unless ``box`` is finite with non-negative width and height, within ``MAX_BOX_PX``."""
    values = box.as_tuple()
    if not all(math.isfinite(v) for v in values):
        raise OmnibenchError(where, f"{what} {values} has a NaN or infinite coordinate")
    if box.w < 0 or box.h < 0:
        raise OmnibenchError(where, f"{what} {values} has a negative width or height")
    if box_too_large(values):
        raise OmnibenchError(where, f"{what} {values} has a coordinate or size past {MAX_BOX_PX:g} px")


def outside_image(x, y, w, h, image_size: tuple[int, int], periodic: bool):
    """Whether boxes ``(x, y, w, h)`` (scalars or arrays) lie entirely outside the image.

    A box touching the image only along an edge counts as outside. On a periodic (ERP) image
    x wraps, so only the rows are checked.
    """
    width, height = image_size
    rows_out = (np.asarray(y) + np.asarray(h) <= 0) | (np.asarray(y) >= height)
    if periodic:
        return rows_out
    return rows_out | (np.asarray(x) + np.asarray(w) <= 0) | (np.asarray(x) >= width)


def _with_box(obj: GroundTruthObject, box: Box) -> GroundTruthObject:
    return replace(obj, box=box)


def _dropped(obj: GroundTruthObject) -> GroundTruthObject:
    """A row of a duplicated id: no identity, an ignore region (neither missed nor a false positive when detected)."""
    return replace(obj, track_id=None, ignore=True, ignore_rule="region")
