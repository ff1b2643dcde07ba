"""Invariants every tracker keeps on arbitrary detection streams (property-based)."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnibench import registry
from omnibench.clips.model import ClipInfo
from omnibench.detectors.base import DetectorOutput
from omnibench.trackers.scenarios import EMPTY_MASK, detection_at

WIDTH, HEIGHT = 640, 320
INFO = ClipInfo(clip_id="prop", fps=10.0, frame_size=(WIDTH, HEIGHT), num_frames=12, projection="equirect")

points = st.tuples(st.floats(0, WIDTH - 1e-3), st.floats(5, HEIGHT - 5), st.floats(2, 40), st.floats(2, 40))
streams = st.lists(st.lists(points, max_size=6), min_size=1, max_size=12)


#: Parameters under which each tracker is checked, and the associations a reported track needs.
CASES = [("paper_kalman", {}, 3), ("paper_kalman", {"n_init": 1}, 1), ("sort", {}, 3), ("s3_multi", {}, 3),
         ("s3_multi", {"n_init": 1}, 1)]


@pytest.mark.parametrize(("name", "params", "n_init"), CASES)
@settings(max_examples=40, deadline=None)
@given(stream=streams, periodic=st.booleans())
def test_states_are_consistent_on_any_stream(name, params, n_init, stream, periodic):
    tracker = registry.trackers.create(name, params)
    tracker.reset(INFO)
    seen_ages: dict[int, tuple[int, int]] = {}
    dead: set[int] = set()
    max_id = 0
    for t, pts in enumerate(stream):
        dets = tuple(detection_at(x, y, w, h, WIDTH if periodic else None) for x, y, w, h in pts)
        states = tracker.update(DetectorOutput(t, EMPTY_MASK, dets, (WIDTH, HEIGHT), periodic))
        ids = [s.track_id for s in states]
        assert len(ids) == len(set(ids))
        matched = [s.detection_index for s in states if s.detection_index is not None]
        assert len(matched) == len(set(matched)) and all(0 <= j < len(dets) for j in matched)
        for s in states:
            assert s.track_id not in dead  # an id is never reused
            assert (s.detection_index is None) == (s.misses > 0)
            if s.track_id in seen_ages:
                frame, age = seen_ages[s.track_id]
                assert s.age == age + (t - frame)
            else:
                assert s.track_id == max_id + 1  # ids count up in order of confirmation, without gaps
                assert s.age >= n_init - 1 and s.misses == 0  # reported only once confirmed, at an association
            max_id = max(max_id, s.track_id)
            seen_ages[s.track_id] = (t, s.age)
            assert (s.predicted is None) == (s.age == 0)
            if periodic:
                assert 0 <= s.estimated[0] < WIDTH
                assert s.predicted is None or 0 <= s.predicted[0] < WIDTH
                assert 0 <= s.box.x < WIDTH
            assert s.covariance[0] > 0 and s.covariance[2] > 0
        dead |= {i for i in seen_ages if i not in ids}
    tracker.reset(INFO)
    states = tracker.update(DetectorOutput(0, EMPTY_MASK, (detection_at(10, 10, 5, 5, WIDTH),), (WIDTH, HEIGHT), True))
    assert [s.track_id for s in states] == ([1] if n_init == 1 else [])  # a track is reported after n_init matches
