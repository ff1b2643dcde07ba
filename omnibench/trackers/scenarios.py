"""Detection streams with known identities, for checking trackers (``docs/reconstructions.md#search-region``).

Each scenario yields :class:`~omnibench.detectors.base.DetectorOutput` values whose
detections come from point objects with known ids, plus the id of the object behind
every detection, so a test (or a measurement) can say whether a tracker kept the
identities. Seeded: the same seed gives the same stream.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from omnibench.camera.seam import Box, iou, union_box, wrap_x
from omnibench.clips.model import Clip
from omnibench.detectors.base import Detection, DetectorOutput
from omnibench.trackers.base import Tracker, TrackState

EMPTY_MASK = np.zeros((1, 1), dtype=np.uint8)
#: Object id of a detection covering several objects (see :func:`merging_stream`); never an identity.
MERGED = 0
#: Object id of a clutter detection, on no object (see :func:`with_clutter`); never an identity.
CLUTTER = -1


@dataclass(frozen=True, slots=True)
class SyntheticFrame:
    """One frame of a scenario: the detector output and the object id of each detection."""

    output: DetectorOutput
    object_ids: tuple[int, ...]


def detection_at(x: float, y: float, w: float, h: float, width: int | None) -> Detection:
    """A detection of a ``w x h`` box centred on ``(x, y)``; x wrapped into ``[0, width)`` when periodic."""
    cx = x if width is None else wrap_x(x, width)
    box = Box(cx - w / 2.0, y - h / 2.0, w, h)
    if width is not None:
        box = box.normalised(width)
    return Detection(box=box, centre=(cx, y), bottom_centre=(cx, y + h / 2.0), contour_length=int(2 * (w + h)),
                     area=w * h)


def point_stream(
    paths: dict[int, Callable[[int], tuple[float, float] | None]],
    frames: int,
    size: tuple[int, int] = (1280, 640),
    periodic: bool = True,
    noise_px: float = 0.0,
    box_px: tuple[float, float] = (10.0, 10.0),
    seed: int = 0,
) -> Iterator[SyntheticFrame]:
    """Detections of objects following ``paths`` (``t -> (x, y)`` or None when undetected), with Gaussian noise.

    Parameters
    ----------
    paths : dict of int to callable
        Object id -> position at frame ``t`` (x may be unwrapped; it is wrapped when periodic).
    frames : int
        Number of frames.
    size : tuple of int
        Image ``(width, height)``.
    periodic : bool
        ERP image (x wraps).
    noise_px : float
        Standard deviation of the detection noise on each axis, px.
    box_px : tuple of float
        Box ``(w, h)`` of every detection.
    seed : int
        Noise seed.
    """
    rng = np.random.default_rng(seed)
    width = size[0] if periodic else None
    for t in range(frames):
        dets, ids = [], []
        for oid in sorted(paths):
            p = paths[oid](t)
            if p is None:
                continue
            nx, ny = rng.normal(0.0, noise_px, 2) if noise_px > 0 else (0.0, 0.0)
            dets.append(detection_at(p[0] + nx, p[1] + ny, box_px[0], box_px[1], width))
            ids.append(oid)
        yield SyntheticFrame(DetectorOutput(t, EMPTY_MASK, tuple(dets), size, periodic), tuple(ids))


def ground_truth_stream(clip: Clip, min_visibility: float = 0.0, min_height: float = 0.0) -> Iterator[SyntheticFrame]:
    """A clip's ground-truth boxes as detections (a perfect detector), to test a tracker on real motion.

    Ignored objects, objects with ``visibility < min_visibility`` (or no visible part) and
    boxes lower than ``min_height`` px are left out. Boxes are in the clip's reference frame;
    ``object_ids`` are the ground-truth identities.
    """
    size = clip.info.ref_size
    width = size[0] if clip.info.periodic else None
    for f in range(clip.info.num_frames):
        objs = [o for o in clip.objects(f) if not o.ignore and o.visibility >= min_visibility
                and o.visibility > 0 and o.box.w > 0 and o.box.h >= min_height]
        dets = tuple(detection_at(*o.box.centre, o.box.w, o.box.h, width) for o in objs)
        yield SyntheticFrame(DetectorOutput(f, EMPTY_MASK, dets, size, clip.info.periodic),
                             tuple(o.track_id for o in objs))


def merging_stream(frames: Sequence[SyntheticFrame], width: int | None) -> list[SyntheticFrame]:
    """The same stream as seen by a blob detector: overlapping boxes become one detection of id :data:`MERGED`."""
    out = []
    for f in frames:
        groups: list[list[int]] = []
        for i, d in enumerate(f.output.detections):
            hit = [g for g in groups if any(iou(d.box, f.output.detections[j].box, width) > 0 for j in g)]
            merged = [i] + [j for g in hit for j in g]
            groups = [g for g in groups if g not in hit] + [merged]
        dets, ids = [], []
        for g in sorted(groups, key=min):
            if len(g) == 1:
                dets.append(f.output.detections[g[0]])
                ids.append(f.object_ids[g[0]])
                continue
            box = union_box([f.output.detections[j].box for j in g], width)
            cx, cy = box.centre
            dets.append(detection_at(cx, cy, box.w, box.h, width))
            ids.append(MERGED)
        out.append(SyntheticFrame(dataclasses.replace(f.output, detections=tuple(dets)), tuple(ids)))
    return out


def with_clutter(
    frames: Sequence[SyntheticFrame], per_frame: int, box_px: tuple[float, float] = (10.0, 10.0), seed: int = 0,
) -> list[SyntheticFrame]:
    """The same stream plus ``per_frame`` clutter detections per frame, uniform over the image, id :data:`CLUTTER`.

    Clutter centres are independent from frame to frame (noise blobs, flicker), with
    ``y`` kept ``box_px[1] / 2`` away from the top and bottom rows.
    """
    rng = np.random.default_rng(seed)
    out = []
    for f in frames:
        width, height = f.output.image_size
        period = width if f.output.periodic else None
        xs = rng.uniform(0.0, width, per_frame)
        ys = rng.uniform(box_px[1] / 2.0, height - box_px[1] / 2.0, per_frame)
        clutter = tuple(detection_at(x, y, box_px[0], box_px[1], period) for x, y in zip(xs, ys, strict=True))
        out.append(SyntheticFrame(dataclasses.replace(f.output, detections=f.output.detections + clutter),
                                  f.object_ids + (CLUTTER,) * per_frame))
    return out


def run(tracker: Tracker, stream: Sequence[SyntheticFrame] | Iterator[SyntheticFrame]) -> list[list[TrackState]]:
    """Feed a stream to ``tracker`` (already reset) and collect the states of every frame."""
    return [tracker.update(f.output) for f in stream]


def matched_ids(frames: Sequence[SyntheticFrame], states: Sequence[Sequence[TrackState]]) -> list[dict[int, int]]:
    """Per frame: object id -> id of the track that took that object's detection this frame."""
    out = []
    for f, frame_states in zip(frames, states, strict=True):
        out.append({f.object_ids[s.detection_index]: s.track_id for s in frame_states if s.detection_index is not None})
    return out


def head_on_scene(
    seed: int, speed: float = 6.0, noise_px: float = 0.7, crossing_frame: int = 30, frames: int = 60,
    size: tuple[int, int] = (1280, 640),
) -> list[SyntheticFrame]:
    """Two objects on one line meeting head-on at ``crossing_frame`` (``docs/reconstructions.md#search-region``)."""
    x_meet, y = size[0] / 2.0, size[1] / 2.0
    paths = {
        1: lambda t: (x_meet + speed * (t - crossing_frame), y),
        2: lambda t: (x_meet - speed * (t - crossing_frame), y),
    }
    return list(point_stream(paths, frames, size=size, noise_px=noise_px, seed=seed))


def identities_survive(frames: Sequence[SyntheticFrame], states: Sequence[Sequence[TrackState]],
                       before: int, after: int) -> bool:
    """True if each object keeps one track id over frames ``<= before`` and ``>= after``, ids distinct.

    Judging starts at the first frame in which every object is matched (trackers that
    confirm tracks late report nothing at first) and must start by ``before``. Frames
    strictly between ``before`` and ``after`` (the crossing itself) are not judged: only
    lasting swaps count (``docs/reconstructions.md#search-region``). An unmatched object in a judged frame fails;
    :data:`MERGED` detections belong to no object.
    """
    per_frame = matched_ids(frames, states)
    objects = sorted({o for f in frames for o in f.object_ids if o != MERGED})
    start = next((t for t, m in enumerate(per_frame) if all(o in m for o in objects)), None)
    if start is None or start > before:
        return False
    ids: dict[int, set[int]] = {o: set() for o in objects}
    for t in range(start, len(per_frame)):
        if before < t < after:
            continue
        for oid in objects:
            ids[oid].add(per_frame[t].get(oid, -1))
    one_each = all(len(v) == 1 and -1 not in v for v in ids.values())
    return one_each and len({next(iter(v)) for v in ids.values()}) == len(objects)


def head_on_survival(make_tracker: Callable[[], Tracker], runs: int = 50, first_seed: int = 0) -> int:
    """Number of seeded head-on runs (``docs/reconstructions.md#search-region``) in which both identities survive the crossing."""
    kept = 0
    for seed in range(first_seed, first_seed + runs):
        frames = head_on_scene(seed)
        tracker = make_tracker()
        states = run(tracker, frames)
        kept += identities_survive(frames, states, before=27, after=33)
    return kept
