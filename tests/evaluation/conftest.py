"""Builders of small clips and record tables for the evaluation tests."""

from __future__ import annotations

from collections.abc import Iterable
from types import SimpleNamespace

import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.model import Clip, ClipInfo, GroundTruthObject
from omnibench.detectors.base import Detection, DetectorOutput
from omnibench.records import JobRecorder
from omnibench.trackers.base import TrackState


def make_clip(objects: dict[int, list[GroundTruthObject]], *, num_frames: int, size=(1000, 500),
              projection="perspective", fps=10.0, exhaustive=True, has_track_ids=True, clip_id="toy") -> Clip:
    """A clip without pixels carrying the given ground truth."""
    info = ClipInfo(clip_id=clip_id, fps=fps, frame_size=size, num_frames=num_frames, projection=projection,
                    exhaustive=exhaustive, has_track_ids=has_track_ids)
    return Clip(info=info, open_frames=lambda: iter(()), ground_truth={f: tuple(v) for f, v in objects.items()})


def detection(box: Box, width: float | None = None) -> Detection:
    """A detection whose centre is its box centre (x wrapped when ``width`` is given)."""
    cx, cy = box.centre
    bx, by = box.bottom_centre
    if width is not None:
        cx, bx = cx % width, bx % width
    return Detection(box=box, centre=(cx, cy), bottom_centre=(bx, by), contour_length=20, area=box.area)


def record(per_frame_dets: dict[int, list[Box]], size, periodic=False,
           per_frame_tracks: dict[int, list[tuple[int, int | None, Box, tuple[float, float] | None]]] | None = None,
           stage_ms: float = 2.0) -> JobRecorder:
    """Record tables: detections per frame, and tracks as (track_id, det index, box, predicted) per frame."""
    rec = JobRecorder()
    width = size[0] if periodic else None
    frames = sorted(set(per_frame_dets) | set(per_frame_tracks or {}))
    for f in frames:
        dets = tuple(detection(b, width) for b in per_frame_dets.get(f, []))
        rec.add_detections(DetectorOutput(frame_index=f, mask=np.zeros((1, 1), np.uint8), detections=dets,
                                          image_size=size, periodic=periodic,
                                          stage_ms={"background": stage_ms, "contours": stage_ms / 2}))
        if per_frame_tracks is not None:
            states = [TrackState(track_id=tid, predicted=pred, estimated=box.centre, velocity=(0.0, 0.0),
                                 detection_index=di, covariance=(1.0, 0.0, 1.0), age=0, misses=0, box=box)
                      for tid, di, box, pred in per_frame_tracks.get(f, [])]
            rec.add_tracks(f, states, tracking_ms=0.5)
    return rec


def frames_except(n: int, missing: Iterable[int]) -> list[int]:
    """Frames ``0..n-1`` without ``missing``."""
    miss = set(missing)
    return [f for f in range(n) if f not in miss]


@pytest.fixture
def build():
    """The builders above, for tests that make their own clips."""
    return SimpleNamespace(make_clip=make_clip, record=record, detection=detection, frames_except=frames_except)


@pytest.fixture
def toy():
    """The hand-computed 3-object, 10-frame toy of ``docs/internals.md`` (see test_toy.py for the expected numbers)."""
    b1, b2, b3 = Box(100, 100, 20, 40), Box(300, 100, 40, 20), Box(600, 100, 20, 40)
    fp_box = Box(800, 300, 10, 10)
    objects = {f: [GroundTruthObject(1, "pedestrian", b1, distance_m=3.0),
                   GroundTruthObject(2, "vehicle", b2, distance_m=12.0),
                   GroundTruthObject(3, "pedestrian", b3)] for f in range(10)}
    clip = make_clip(objects, num_frames=10)
    dets: dict[int, list[Box]] = {f: [] for f in range(10)}
    tracks: dict[int, list] = {f: [] for f in range(10)}
    for f in range(10):
        if f not in (3, 4):
            dets[f].append(b1)
            tid = 1 if f < 3 else 4
            born = f in (0, 5)
            tracks[f].append((tid, len(dets[f]) - 1, b1, None if born else (b1.centre[0] + 1.0, b1.centre[1])))
        dets[f].append(b2)
        tracks[f].append((2, len(dets[f]) - 1, b2, None if f == 0 else (b2.centre[0] + 1.0, b2.centre[1])))
        if f != 7:
            dets[f].append(b3)
            tracks[f].append((3, len(dets[f]) - 1, b3, None if f == 0 else (b3.centre[0] + 1.0, b3.centre[1])))
        if f == 5:
            dets[f].append(fp_box)
            tracks[f].append((5, len(dets[f]) - 1, fp_box, None))
    return clip, record(dets, (1000, 500), per_frame_tracks=tracks)
