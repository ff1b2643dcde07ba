"""Motion state of annotated objects: moving, or waiting and for how long (``docs/metrics.md``).

[P] is about *moving* objects, and argues (Sec. III-A) that background subtraction was
chosen because frame subtraction cannot detect pedestrians waiting at the intersection.
To test that, every annotated object carries per frame whether it moves and how long it
has stood still so far (:attr:`~omnibench.clips.model.GroundTruthObject.moving`,
:attr:`~omnibench.clips.model.GroundTruthObject.waiting_s`). Two rules, both RECON (the
paper defines neither):

* **Ground rule** (synthetic scenes, exact positions): an object moves when its ground
  speed (central difference of its ground positions, one-sided at the ends of its track;
  the rule of :func:`omnibench.clips.synth.truth.ground_velocity`) exceeds
  :data:`MOVING_SPEED_MPS` = 0.2 m/s. That is a third of the slowest wheelchair
  (0.6 m/s) and far below walking (1.2 m/s), while queued vehicles and waiting
  pedestrians of the simulation stand at exactly 0.
* **Box rule** (real clips with track ids): the box of a track is compared between the
  first and the last annotation of that track within :data:`BOX_WINDOW_S` = 1 s centred on
  the frame; the box moves ``max(|centre displacement|, |size change|) / mean size`` box
  sizes per second (size = ``sqrt(w·h)``, centre displacement the short way across the
  ERP seam), and the object moves when that exceeds :data:`BOX_MOVING_RATE` = 0.15 per
  second. A pedestrian crossing the view moves about one box size per second and one
  walking straight at the camera 10 m away about 0.3 (its box grows), while annotation
  jitter of a few per cent of the box at both ends of the window stays below 0.15. A track
  seen in one frame only has no window: its state stays unknown (None).

Waiting time, both rules: while an object moves it is 0; when it stands, it is the time
since its last moving annotation, or, when it has stood since its first annotation, the
time since then counting the current frame (plus what the simulation knows it stood
before the clip began). Clips without track ids cannot follow an object: their state stays
None.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from omnibench.camera.seam import wrapped_dx_array
from omnibench.clips.formats.object_table import FrameTable
from omnibench.clips.model import ClipInfo, GroundTruthObject

MOVING_SPEED_MPS = 0.2
BOX_WINDOW_S = 1.0
BOX_MOVING_RATE = 0.15


def waiting_times(frames: np.ndarray, moving: np.ndarray, fps: float, still_before_s: float = 0.0) -> np.ndarray:
    """Seconds stood still so far at each sample of one track (0 where it moves).

    Parameters
    ----------
    frames : ndarray of int
        Increasing frame indices of the track's samples (gaps allowed).
    moving : ndarray of bool
        Motion state per sample.
    fps : float
        Frame rate.
    still_before_s : float
        Seconds the object had already stood before its first sample.

    Returns
    -------
    ndarray of float
        Per sample: 0 while moving; else ``(frame - frame of the last moving sample) / fps``,
        or ``(frame - first frame + 1) / fps + still_before_s`` when no sample before it moved.
    """
    frames = np.asarray(frames, dtype=np.int64)
    moving = np.asarray(moving, dtype=bool)
    idx = np.arange(frames.size)
    last_moving = np.maximum.accumulate(np.where(moving, idx, -1))
    out = np.zeros(frames.size)
    standing = ~moving
    after_move = standing & (last_moving >= 0)
    out[after_move] = (frames[after_move] - frames[last_moving[after_move]]) / fps
    from_start = standing & (last_moving < 0)
    out[from_start] = (frames[from_start] - frames[0] + 1) / fps + still_before_s
    return out


def ground_motion_state(x: np.ndarray, z: np.ndarray, fps: float, still_before_s: float = 0.0
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Ground rule: ``(moving, waiting_s)`` per frame of a track sampled at every frame.

    Parameters
    ----------
    x, z : ndarray
        Ground positions in metres, one per consecutive frame.
    fps : float
        Frame rate.
    still_before_s : float
        Seconds the object had already stood before its first frame.
    """
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    if x.size < 2:
        speed = np.zeros(x.size)
    else:
        speed = np.hypot(np.gradient(x, 1.0 / fps), np.gradient(z, 1.0 / fps))
    moving = speed > MOVING_SPEED_MPS
    return moving, waiting_times(np.arange(x.size), moving, fps, still_before_s)


def box_motion_state(frames: np.ndarray, boxes: np.ndarray, fps: float, periodic_width: float | None
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Box rule for one track: ``(moving, waiting_s, known)`` per sample.

    Parameters
    ----------
    frames : ndarray of int
        Increasing frame indices of the track's annotations.
    boxes : ndarray, shape (n, 4)
        ``x, y, w, h`` per annotation.
    fps : float
        Frame rate.
    periodic_width : float or None
        ERP width (centre displacement taken the short way round); None for perspective clips.

    Returns
    -------
    tuple of ndarray
        ``moving`` (bool), ``waiting_s`` (float, seconds) and ``known`` (bool: False where
        the window holds a single annotation; ``moving`` and ``waiting_s`` mean nothing there).
    """
    frames = np.asarray(frames, dtype=np.int64)
    boxes = np.asarray(boxes, dtype=float).reshape(-1, 4)
    half = 0.5 * BOX_WINDOW_S * fps
    j0 = np.searchsorted(frames, frames - half, side="left")
    j1 = np.searchsorted(frames, frames + half, side="right") - 1
    dt = (frames[j1] - frames[j0]) / fps
    known = dt > 0
    cx, cy = boxes[:, 0] + boxes[:, 2] / 2, boxes[:, 1] + boxes[:, 3] / 2
    size = np.sqrt(np.maximum(boxes[:, 2] * boxes[:, 3], 1e-12))
    shift = np.hypot(wrapped_dx_array(cx[j1], cx[j0], periodic_width), cy[j1] - cy[j0])
    change = np.maximum(shift, np.abs(size[j1] - size[j0])) / (0.5 * (size[j0] + size[j1]))
    rate = np.divide(change, dt, out=np.zeros_like(change), where=known)
    moving = rate > BOX_MOVING_RATE
    waiting = np.zeros(frames.size)
    # waiting times restart after a sample whose state is unknown (nothing to say across it)
    run_start = 0
    for k in range(frames.size + 1):
        if k == frames.size or not known[k]:
            if k > run_start:
                waiting[run_start:k] = waiting_times(frames[run_start:k], moving[run_start:k], fps)
            run_start = k + 1
    return moving, waiting, known


def rows_motion_state(frames: np.ndarray, track_ids: np.ndarray, has_id: np.ndarray, boxes: np.ndarray, fps: float,
                      periodic_width: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Box rule over the object rows of a whole clip: ``(moving, waiting_s)`` per row, NaN where unknown.

    Parameters
    ----------
    frames : ndarray of int
        Frame of each row.
    track_ids : ndarray of int
        Track id of each row (``int64``, exact; any value where ``has_id`` is false).
    has_id : ndarray of bool
        Whether the row has a track id (without one its state is unknown).
    boxes : ndarray, shape (n, 4)
        ``x, y, w, h`` per row.
    fps : float
        Frame rate.
    periodic_width : float or None
        ERP width, None for perspective clips.

    Returns
    -------
    tuple of ndarray
        ``moving`` as 1.0 / 0.0 / NaN and ``waiting_s`` in seconds (NaN where unknown), per row.
    """
    n = len(frames)
    moving, waiting = np.full(n, np.nan), np.full(n, np.nan)
    with_id = np.flatnonzero(has_id)
    order = with_id[np.lexsort((frames[with_id], track_ids[with_id]))]
    if order.size == 0:
        return moving, waiting
    ids = track_ids[order]
    cuts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1], True])
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        rows = order[a:b]
        m, w, known = box_motion_state(frames[rows], boxes[rows], fps, periodic_width)
        moving[rows[known]] = m[known]
        waiting[rows[known]] = np.round(w[known], 4)
    return moving, waiting


def with_motion_state(info: ClipInfo, ground_truth: Mapping[int, tuple[GroundTruthObject, ...]]
                      ) -> Mapping[int, tuple[GroundTruthObject, ...]]:
    """Fill ``moving`` and ``waiting_s`` by the box rule on a clip with track ids that lacks them.

    Ground truth that already carries a motion state for some object (synthetic clips, a
    file that stored it) is returned unchanged, as is the ground truth of a clip without
    track ids (the state stays unknown). A
    :class:`~omnibench.clips.formats.object_table.FrameTable` stays one (filled column-wise).
    """
    if not info.has_track_ids or not ground_truth:
        return ground_truth
    periodic_width = float(info.ref_size[0]) if info.periodic else None
    if isinstance(ground_truth, FrameTable):
        if ground_truth.has_motion_state:
            return ground_truth
        frames, track_ids, has_id, boxes = ground_truth.row_arrays()
        return ground_truth.with_motion_state(*rows_motion_state(frames, track_ids, has_id, boxes, info.fps,
                                                                 periodic_width))
    if any(o.moving is not None for objs in ground_truth.values() for o in objs):
        return ground_truth
    refs = [(f, p) for f in sorted(ground_truth) for p in range(len(ground_truth[f]))]
    objs = [ground_truth[f][p] for f, p in refs]
    frames = np.array([f for f, _ in refs], dtype=np.int64)
    track_ids = np.array([0 if o.track_id is None else o.track_id for o in objs], dtype=np.int64)
    has_id = np.array([o.track_id is not None for o in objs], dtype=bool)
    boxes = np.array([o.box.as_tuple() for o in objs], dtype=float).reshape(-1, 4)
    moving, waiting = rows_motion_state(frames, track_ids, has_id, boxes, info.fps, periodic_width)
    out: dict[int, list[GroundTruthObject]] = {f: [] for f in sorted(ground_truth)}
    for (f, _), o, m, w in zip(refs, objs, moving.tolist(), waiting.tolist(), strict=True):
        out[f].append(o if m != m else replace(o, moving=m == 1.0, waiting_s=w))
    return {f: tuple(v) for f, v in out.items()}
