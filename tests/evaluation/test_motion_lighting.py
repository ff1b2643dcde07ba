"""Known answers of the motion-state and lighting families and of the strict FP reading (``docs/metrics.md``)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from omnibench.camera.seam import Box
from omnibench.clips.model import FrameConditions, GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job
from tests.evaluation.conftest import make_clip, record

SETTINGS = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=200)
N = 20
WALKER, WAITER, CAR = Box(100, 100, 20, 40), Box(400, 100, 20, 40), Box(700, 100, 40, 20)


def _objects(with_state: bool) -> dict[int, list[GroundTruthObject]]:
    """A walker (moving, always detected), a waiting pedestrian (detected in frames 0-4 only) and a car that moves
    for 10 frames and then waits (never detected while waiting)."""
    out = {}
    for f in range(N):
        car_moving = f < 10
        state = (lambda moving, waited: {"moving": moving, "waiting_s": waited}) if with_state else (
            lambda moving, waited: {})
        out[f] = [GroundTruthObject(1, "pedestrian", WALKER, distance_m=4.0, **state(True, 0.0)),
                  GroundTruthObject(2, "pedestrian", WAITER, distance_m=8.0, **state(False, 1.0 + f * 0.5)),
                  GroundTruthObject(3, "vehicle", CAR, distance_m=12.0,
                                    **state(car_moving, 0.0 if car_moving else (f - 9) * 0.1))]
    return out


def _detections() -> dict[int, list[Box]]:
    return {f: [WALKER] + ([WAITER] if f < 5 else []) + ([CAR] if f < 10 else []) for f in range(N)}


def _run(clip, dets, extra_fp: dict[int, int] | None = None, fragments: dict[int, int] | None = None):
    per_frame = {f: list(boxes) for f, boxes in dets.items()}
    for f, k in (extra_fp or {}).items():
        per_frame[f] += [Box(900 - 12 * i, 400, 8, 8) for i in range(k)]
    for f, k in (fragments or {}).items():
        per_frame[f] += [Box(WALKER.x + 2, WALKER.y + 2 + i, 6, 6) for i in range(k)]
    rec = record(per_frame, (1000, 500))
    job = evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500), periodic=False,
                       settings=SETTINGS, pixel=None, detector_label="det")
    return combine([job], SETTINGS).methods["det"]


def test_motion_states_split_the_detection_rate():
    m = _run(make_clip(_objects(True), num_frames=N), _detections())
    states = m.motion_detection_rate
    moving = states["moving"]["all"]["all"].frame
    assert (moving.hits, moving.total) == (20 + 10, 20 + 10)      # walker 20 frames + car's 10 moving frames
    waiting = states["waiting"]["all"]["all"].frame
    assert (waiting.hits, waiting.total) == (5, 20 + 10)          # waiter detected in 5 of 20, car in 0 of 10
    assert states["waiting"]["pedestrian"]["all"].frame.rate == 5 / 20
    # waiting time buckets: the waiter waited 1.0 + 0.5 f s (< 3 s for f <= 3), the car at most 1 s
    under3 = states["waiting <3 s"]["all"]["all"].frame
    assert (under3.hits, under3.total) == (4, 4 + 10)
    assert states["waiting 3-10 s"]["all"]["all"].frame.total == 14   # f = 4 .. 17
    assert states["waiting >10 s"]["all"]["all"].frame.total == 2     # f = 18, 19
    assert set(states["moving"]["all"]) >= {"0-5", "10-15", "all"}    # moving keeps distance bins
    assert set(states["waiting"]["all"]) == {"all"}                    # waiting states: all distances only


def test_without_motion_state_the_family_is_absent_and_says_why():
    m = _run(make_clip(_objects(False), num_frames=N), _detections())
    assert m.motion_detection_rate is None
    assert any("motion state: no scored object carries one" in n for n in m.notes)


def _lit_clip(events: slice):
    """A clip with lighting events in ``events``, at 1 fps: every frame a block of 1 s (a unit of FP intervals)."""
    flags = np.zeros(N, bool)
    flags[events] = True
    clip = make_clip(_objects(True), num_frames=N, fps=1.0)
    return dataclasses.replace(clip, frame_conditions=FrameConditions(
        light_change=flags * 0.05, lighting_event=flags, window_frames=10, threshold=0.02))


def test_lighting_splits_frames_into_steady_and_event():
    m = _run(_lit_clip(slice(10, 15)), _detections(), extra_fp={f: 2 for f in range(10, 15)})
    steady, event = m.lighting.steady, m.lighting.event
    assert (steady.frames, event.frames) == (15, 5)
    # steady frames: f 0-9 have walker (+ waiter for f < 5) + car, f 15-19 the walker only; no FP
    assert (steady.tp, steady.fp) == (10 + 5 + 10 + 5, 0)
    assert (event.tp, event.fp) == (5, 10)
    assert event.fp_rate == 10 / 15
    # no FP in any of 15 steady frames (blocks): the bootstrap would give zero width, so blocks count as
    # trials (exact Clopper-Pearson upper bound of 0/15 at 95 %: 1 - 0.025 ** (1 / 15))
    assert steady.fp_rate == 0.0 and steady.fp_rate_low == 0.0
    assert math.isclose(steady.fp_rate_high, 1 - 0.025 ** (1 / 15), rel_tol=1e-9)
    assert event.detection_rate == 5 / 15                      # 3 objects x 5 frames, only the walker detected
    assert steady.detection_rate == (15 + 5 + 10) / 45
    assert event.fp_rate_low <= event.fp_rate <= event.fp_rate_high
    assert math.isnan(event.detection_rate_low)                 # 3 objects: fewer than 5 units, no interval
    # one clip: intervals over its units, marked as such
    assert (steady.fp_rate_interval, steady.fp_rate_clusters, event.fp_rate_interval) == ("units", 1, "units")
    assert (event.detection_rate_interval, event.detection_rate_clusters) == ("none", 1)


def test_lighting_event_frames_of_one_block_share_a_unit():
    # at 10 fps the 20 frames are 2 blocks: the 5 event frames lie in the second; 1 unit, no interval
    clip = _lit_clip(slice(10, 15))
    clip = dataclasses.replace(clip, info=dataclasses.replace(clip.info, fps=10.0))
    event = _run(clip, _detections(), extra_fp={f: 2 for f in range(10, 15)}).lighting.event
    assert (event.tp, event.fp) == (5, 10)
    assert math.isnan(event.fp_rate_low) and event.fp_rate_interval == "none"


def test_clips_without_a_lighting_record_have_no_lighting_section():
    assert _run(make_clip(_objects(True), num_frames=N), _detections()).lighting is None


def test_strict_reading_counts_fragments_and_reports_detections_per_match():
    m = _run(make_clip(_objects(True), num_frames=N, fps=1.0), _detections(), fragments={f: 2 for f in range(N)})
    fp = m.false_positives
    assert fp.duplicates == 40 and fp.fp == 0
    assert fp.fp_rate == 0.0                                     # paper reading: fragments are not FPs
    assert fp.fp_rate_one_to_one == 40 / (fp.tp + 40)           # strict reading: they are
    assert fp.fp_rate_one_to_one_low <= fp.fp_rate_one_to_one <= fp.fp_rate_one_to_one_high
    assert fp.detections_per_match == (fp.tp + 40) / fp.tp
