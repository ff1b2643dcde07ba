"""sort: SORT-style baseline (confirmation, size models, costs)."""

import pytest

from omnibench.detectors.base import DetectorOutput
from omnibench.trackers.scenarios import EMPTY_MASK, detection_at, point_stream, run
from omnibench.trackers.sort import SortTracker


def test_tracks_are_reported_after_min_hits_with_ids_in_order_of_confirmation():
    # object 1 appears at frame 3, object 2 at frame 0: object 2 is confirmed first
    frames = list(point_stream({1: lambda t: (300.0 + 2 * t, 200.0) if t >= 3 else None,
                                2: lambda t: (800.0, 300.0 + t)}, 12, box_px=(20, 30)))
    states = run(SortTracker(min_hits=3), frames)
    assert [len(f) for f in states[:6]] == [0, 0, 1, 1, 1, 2]
    assert states[2][0].track_id == 1 and states[2][0].estimated[0] == pytest.approx(800.0)
    assert {s.track_id: round(s.estimated[0]) for s in states[5]} == {1: 800, 2: 310}
    assert states[2][0].age == 2


def test_single_spurious_detection_is_never_reported():
    frames = list(point_stream({1: lambda t: (500.0, 300.0), 2: lambda t: (100.0, 100.0) if t == 4 else None}, 10))
    states = run(SortTracker(), frames)
    assert {s.track_id for f in states for s in f} == {1}


@pytest.mark.parametrize("size_model", ["wh", "area_aspect"])
def test_filter_box_follows_a_growing_object_while_coasting(size_model):
    size = (1280, 640)

    def frame(t):
        w, h = 20.0 + t, 40.0 + 2 * t  # approaching object: grows, constant aspect 1:2
        dets = (detection_at(600.0 + 3 * t, 300.0, w, h, size[0]),) if t < 30 else ()
        return DetectorOutput(t, EMPTY_MASK, dets, size, True)

    tracker = SortTracker(size_model=size_model)
    outputs = [frame(t) for t in range(32)]
    states = [tracker.update(out) for out in outputs]
    assert states[29][0].box == outputs[29].detections[0].box  # matched: the detection's box
    coasting = states[31][0]
    assert coasting.misses == 2
    assert coasting.box.w == pytest.approx(51.0, abs=1.5) and coasting.box.h == pytest.approx(102.0, abs=3.0)
    assert coasting.box.centre[0] == pytest.approx(600.0 + 93, abs=1.0)


@pytest.mark.parametrize("cost", ["iou", "centre_distance"])
def test_cost_gate_rejects_a_far_jump(cost):
    frames = list(point_stream({1: lambda t: (400.0 if t < 6 else 520.0, 300.0)}, 8, box_px=(20, 20)))
    states = run(SortTracker(cost=cost, min_hits=1), frames)
    assert [(s.track_id, s.misses) for s in states[6]] == [(1, 1), (2, 0)]
