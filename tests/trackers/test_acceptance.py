"""Every tracker: seam crossing, standing pedestrian, death after N misses, reset."""

import pytest

from omnibench.camera.seam import wrapped_dx
from omnibench.trackers.scenarios import matched_ids, point_stream, run


def _single_id_throughout(frames, states, first_judged):
    """Ids matched to object 1 from ``first_judged`` on (every frame must have a match)."""
    per_frame = matched_ids(frames, states)
    return [m.get(1) for m in per_frame[first_judged:]]


@pytest.mark.parametrize("width", [640, 1280, 1920])
@pytest.mark.parametrize("velocity", [(6.0, 0.0), (-6.0, 0.0), (4.0, 1.5)])
def test_straight_line_target_crossing_the_seam_keeps_one_id(make_tracker, width, velocity):
    vx, vy = (v * width / 1280 for v in velocity)
    x0 = width - 30 * vx if vx > 0 else -30 * vx  # reaches the seam at frame 30
    frames = list(point_stream({1: lambda t: (x0 + vx * t, 200 + vy * t)}, 60, size=(width, width // 2),
                               noise_px=0.5, box_px=(20, 24), seed=3))
    assert any(f.output.detections[0].box.crosses_seam(width) for f in frames)  # boxes do run across the edge
    states = run(make_tracker(), frames)
    ids = _single_id_throughout(frames, states, first_judged=5)
    assert ids == [1] * len(ids)
    for t, frame_states in enumerate(states[5:], start=5):
        (s,) = frame_states  # no spurious track at the seam
        assert 0 <= s.estimated[0] < width
        assert abs(wrapped_dx(s.estimated[0], x0 + vx * t, width)) < 3.0
        assert 0 <= s.box.x < width
        assert s.box == frames[t].output.detections[s.detection_index].box  # matched: the detection's box


def test_non_periodic_image_does_not_wrap(make_tracker):
    """In a perspective image the right and left edges are far apart: leaving right and entering left is a new object."""
    frames = list(point_stream({1: lambda t: (1280 - 60 + 6 * t if t < 10 else 6 * (t - 10), 300)}, 30,
                               periodic=False, box_px=(20, 20)))
    states = run(make_tracker(), frames)
    ids = [m.get(1) for m in matched_ids(frames, states)]
    assert ids[5] != ids[25]


def test_pedestrian_standing_still_for_100_frames_keeps_its_id(make_tracker):
    frames = list(point_stream({1: lambda t: (410.0, 380.0)}, 100, noise_px=0.7, box_px=(12, 30), seed=11))
    states = run(make_tracker(), frames)
    ids = _single_id_throughout(frames, states, first_judged=3)
    assert ids == [1] * len(ids)
    assert all(len(s) == 1 for s in states[3:])


def test_track_that_loses_its_detections_dies_after_n_misses(make_tracker, tracker_name):
    n = 5
    key = "max_age" if tracker_name == "sort" else "max_coast"
    frames = list(point_stream({1: lambda t: (500.0 + 3 * t, 300.0) if t < 20 else None}, 40, box_px=(16, 16)))
    states = run(make_tracker(**{key: n}), frames)
    assert [s.misses for s in states[19]] == [0]
    for k in range(1, n + 1):
        (s,) = states[19 + k]
        assert (s.track_id, s.misses, s.detection_index) == (1, k, None)
        assert s.estimated[0] == pytest.approx(500.0 + 3 * (19 + k), abs=1.0)  # coasting on the prediction
        assert s.box.centre == pytest.approx(s.estimated, abs=1e-6)  # the box moves with the prediction
    assert all(frame == [] for frame in states[20 + n:])


def test_reset_leaves_no_track_and_restarts_ids(make_tracker, info):
    tracker = make_tracker()
    first = list(point_stream({1: lambda t: (100.0 + 2 * t, 300.0), 2: lambda t: (700.0, 200.0 - t),
                               3: lambda t: (1000.0, 500.0)}, 20, box_px=(14, 14)))
    states = run(tracker, first)
    assert {s.track_id for s in states[-1]} == {1, 2, 3}
    tracker.reset(info)
    second = list(point_stream({7: lambda t: (900.0, 100.0 + t)}, 10, box_px=(14, 14)))  # frame indices restart at 0
    states = run(tracker, second)
    assert all(len(frame) <= 1 for frame in states)
    assert {s.track_id for frame in states for s in frame} == {1}
    assert all(s.estimated[0] == pytest.approx(900.0, abs=0.5) for frame in states for s in frame)
