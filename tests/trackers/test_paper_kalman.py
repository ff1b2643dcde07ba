"""paper_kalman ([P] Sec. IV, ``docs/reconstructions.md#search-region``): update modes, gates, candidate rules, assignment, input errors."""

import numpy as np
import pytest
from filterpy.common import Q_discrete_white_noise

from omnibench import registry
from omnibench.detectors.base import DetectorOutput
from omnibench.errors import OmnibenchError
from omnibench.trackers.paper_kalman import PaperKalmanTracker
from omnibench.trackers.scenarios import EMPTY_MASK, detection_at, head_on_scene, point_stream, run


def _frame(t, points, size=(1280, 640), box=(10.0, 10.0), periodic=True):
    dets = tuple(detection_at(x, y, box[0], box[1], size[0] if periodic else None) for x, y in points)
    return DetectorOutput(t, EMPTY_MASK, dets, size, periodic)


def _feed(tracker, per_frame, **kw):
    return [tracker.update(_frame(t, pts, **kw)) for t, pts in enumerate(per_frame)]


def test_paper_mode_replaces_position_and_takes_finite_difference_velocity():
    states = _feed(PaperKalmanTracker(mode="paper", n_init=1), [[(100.0 + 5 * t, 200.0)] for t in range(6)])
    born = states[0][0]
    assert (born.predicted, born.estimated, born.velocity, born.age, born.detection_index) == (
        None, (100.0, 200.0), (0.0, 0.0), 0, 0)
    one = states[1][0]
    assert one.predicted == (100.0, 200.0)  # v0 = 0: the history is pre-filled with the first detection
    assert one.estimated == (105.0, 200.0) and one.velocity == (5.0, 0.0)
    for t in range(2, 6):
        s = states[t][0]
        assert s.predicted == pytest.approx((100.0 + 5 * t, 200.0))  # exact: Q = 0, constant velocity
        assert s.estimated == (100.0 + 5 * t, 200.0) and s.age == t
        assert s.covariance == pytest.approx((1.5**2, 0.0, 1.5**2))


def test_kalman_mode_matches_the_textbook_filter():
    rng = np.random.default_rng(5)
    zs = [(300.0 + 4 * t + rng.normal(0, 1), 150.0 - 2 * t + rng.normal(0, 1)) for t in range(12)]
    states = _feed(PaperKalmanTracker(mode="kalman", n_init=1, sigma_z=1.5, sigma_a=2.0, sigma_v0=10.0), [[z] for z in zs])
    f = np.array([[1, 1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 1], [0, 0, 0, 1]], float)
    h = np.array([[1, 0, 0, 0], [0, 0, 1, 0]], float)
    q = Q_discrete_white_noise(dim=2, dt=1.0, var=4.0, block_size=2)
    r = np.eye(2) * 1.5**2
    x = np.array([zs[0][0], 0, zs[0][1], 0])
    p = np.diag([1.5**2, 100, 1.5**2, 100])
    for t in range(1, 12):
        x, p = f @ x, f @ p @ f.T + q
        s = states[t][0]
        assert s.predicted == pytest.approx((x[0], x[2]))
        k = p @ h.T @ np.linalg.inv(h @ p @ h.T + r)
        x = x + k @ (np.array(zs[t]) - h @ x)
        p = (np.eye(4) - k @ h) @ p
        assert s.estimated == pytest.approx((x[0], x[2]))
        assert s.velocity == pytest.approx((x[1], x[3]))
        assert s.covariance == pytest.approx((p[0, 0], p[0, 2], p[2, 2]), rel=1e-6)
    assert states[-1][0].velocity == pytest.approx((4.0, -2.0), abs=0.6)


def _static_then_jump(width, jump, box=10.0):
    size = (width, width // 2)
    tracker = PaperKalmanTracker(n_init=1)  # every track reported: the new track on a jump shows
    per_frame = [[(400.0, 200.0)]] * 5 + [[(400.0 + jump, 200.0)]]
    return _feed(tracker, per_frame, size=size, box=(box, box))[-1]


def test_search_region_is_15_px_at_1280_and_scales_with_the_width():
    assert [(s.track_id, s.misses) for s in _static_then_jump(1280, 20.0)] == [(1, 1), (2, 0)]
    assert [(s.track_id, s.misses) for s in _static_then_jump(2560, 20.0)] == [(1, 0)]
    assert [(s.track_id, s.misses) for s in _static_then_jump(1280, 14.0)] == [(1, 0)]


def test_search_region_is_at_least_the_previous_box_size():
    assert [(s.track_id, s.misses) for s in _static_then_jump(1280, 40.0, box=45.0)] == [(1, 0)]


def test_young_tracks_use_the_birth_gate():
    near = _feed(PaperKalmanTracker(n_init=1), [[(400.0, 200.0)], [(455.0, 200.0)]])[-1]
    far = _feed(PaperKalmanTracker(n_init=1), [[(400.0, 200.0)], [(465.0, 200.0)]])[-1]
    assert [(s.track_id, s.misses) for s in near] == [(1, 0)]
    assert [(s.track_id, s.misses) for s in far] == [(1, 1), (2, 0)]


MOVING = [[(100.0 + 5 * t, 300.0)] for t in range(10)]  # p_est at t = 9 is (145, 300), p_pred at t = 10 is (150, 300)


@pytest.mark.parametrize(("rule", "chosen"), [("paper_direction", 1), ("direction_veto", 0)])
def test_several_candidates_aligned_rule_versus_nearest_after_veto(rule, chosen):
    # candidate 0: nearest to the prediction, 31 deg off the heading; candidate 1: on the heading line, 10 px ahead
    states = _feed(PaperKalmanTracker(mode="paper", candidate_rule=rule), [*MOVING, [(150.0, 303.0), (160.0, 300.0)]])
    track = next(s for s in states[-1] if s.track_id == 1)
    assert track.detection_index == chosen


def test_direction_veto_drops_a_candidate_behind_the_track():
    # candidate 0 is nearest to the prediction but lies behind the last estimate (135 deg off the heading)
    states = _feed(PaperKalmanTracker(mode="paper"), [*MOVING, [(144.0, 301.0), (160.0, 300.0)]])
    assert next(s for s in states[-1] if s.track_id == 1).detection_index == 1


def test_undefined_heading_takes_the_nearest_candidate():
    static = [[(300.0, 300.0)]] * 6
    for rule in ("paper_direction", "direction_veto"):
        states = _feed(PaperKalmanTracker(candidate_rule=rule), [*static, [(310.0, 300.0), (297.0, 301.0)]])
        assert next(s for s in states[-1] if s.track_id == 1).detection_index == 1


def test_global_assignment_removes_the_track_order_dependence():
    static = [[(100.0, 300.0), (118.0, 300.0)]] * 5
    last = [(108.0, 300.0), (88.0, 300.0)]
    greedy = _feed(PaperKalmanTracker(assignment="greedy", n_init=1), [*static, last], box=(8, 8))[-1]
    glob = _feed(PaperKalmanTracker(assignment="global", n_init=1), [*static, last], box=(8, 8))[-1]
    # greedy: the older track 1 takes its nearest (108), track 2 is left without, 88 starts track 3
    assert [(s.track_id, s.detection_index) for s in greedy] == [(1, 0), (2, None), (3, 1)]
    assert [(s.track_id, s.detection_index) for s in glob] == [(1, 1), (2, 0)]


def test_frame_gap_predicts_over_the_gap():
    tracker = PaperKalmanTracker(mode="paper")
    for t in range(4):
        tracker.update(_frame(t, [(100.0 + 3 * t, 50.0)]))
    (s,) = tracker.update(_frame(6, [(118.0, 50.0)]))
    assert s.predicted == pytest.approx((118.0, 50.0))
    assert s.velocity == pytest.approx((3.0, 0.0))


def test_same_input_gives_the_same_states():
    frames = head_on_scene(seed=4)
    assert run(PaperKalmanTracker(), frames) == run(PaperKalmanTracker(), frames)


def test_registered_with_typed_parameters_and_summary():
    info = registry.trackers.get("paper_kalman")
    assert info.summary.startswith("[P] Sec. IV tracker")
    assert {p.name for p in info.params} >= {"mode", "candidate_rule", "assignment", "gate_px", "n_init", "max_coast"}
    assert all(p.doc for p in info.params)
    with pytest.raises(OmnibenchError, match="gate_px"):
        registry.trackers.create("paper_kalman", {"gate_px": 0}, where="trackers[0].params")
    with pytest.raises(OmnibenchError, match="did you mean 'max_coast'"):
        registry.trackers.create("paper_kalman", {"max_coas": 3}, where="trackers[0].params")
    with pytest.raises(OmnibenchError, match="assignment"):
        PaperKalmanTracker(candidate_rule="paper_direction", assignment="global")


def test_bad_input_raises_one_clear_error():
    tracker = PaperKalmanTracker()
    tracker.update(_frame(3, [(10.0, 10.0)]))
    with pytest.raises(OmnibenchError, match="frame 3: frame index does not increase"):
        tracker.update(_frame(3, [(10.0, 10.0)]))
    with pytest.raises(OmnibenchError, match="image geometry changed"):
        tracker.update(_frame(4, [(10.0, 10.0)], size=(640, 320)))
    with pytest.raises(OmnibenchError, match="frame 5 detection 1: non-finite"):
        tracker.update(_frame(5, [(10.0, 10.0), (float("nan"), 3.0)]))


def test_noisy_stream_reports_every_live_track_every_frame():
    frames = list(point_stream({1: lambda t: (200.0 + 2 * t, 100.0), 2: lambda t: (900.0, 500.0 - 3 * t)}, 30,
                               noise_px=0.7, seed=2))
    states = run(PaperKalmanTracker(), frames)
    assert states[:2] == [[], []]  # tentative until the third association (n_init = 3)
    assert all(sorted(s.track_id for s in frame) == [1, 2] for frame in states[2:])
    assert all(s.detection_index is not None and s.misses == 0 for frame in states for s in frame)


def test_elliptical_gate_follows_the_filter_uncertainty():
    def last(per_frame):
        return [(s.track_id, s.misses) for s in _feed(PaperKalmanTracker(gate_shape="ellipse", n_init=1), per_frame)[-1]]

    static = [[(400.0, 200.0)]] * 10
    # a settled static track (sigma_z 1.5, sigma_a 2): S = H P- H' + R is about 11 I px², radius about 10 px
    assert last([*static, [(408.0, 200.0)]]) == [(1, 0)]
    assert last([*static, [(413.0, 200.0)]]) == [(1, 1), (2, 0)]
    # a new track is uncertain about its velocity (sigma_v0 = 10 px/frame): a 25 px step is inside
    assert last([[(400.0, 200.0)], [(425.0, 200.0)]]) == [(1, 0)]
    assert last([[(400.0, 200.0)], [(460.0, 200.0)]]) == [(1, 1), (2, 0)]


def test_elliptical_gate_threshold_is_the_squared_mahalanobis_distance():
    tracker = PaperKalmanTracker(gate_shape="ellipse", n_init=1, sigma_a=0.0, sigma_v0=1e-6, sigma_z=2.0)
    tracker.update(_frame(0, [(400.0, 200.0)]))
    # P- = diag(4, ., 4, .) (no process noise, no velocity spread), R = 4 I: S = 8 I, gate radius sqrt(9.21 * 8) = 8.58
    inside = tracker.update(_frame(1, [(400.0 + 8.5, 200.0)]))
    assert [(s.track_id, s.misses) for s in inside] == [(1, 0)]
    tracker = PaperKalmanTracker(gate_shape="ellipse", n_init=1, sigma_a=0.0, sigma_v0=1e-6, sigma_z=2.0)
    tracker.update(_frame(0, [(400.0, 200.0)]))
    outside = tracker.update(_frame(1, [(400.0 + 6.1, 200.0 + 6.1)]))  # radius 8.63
    assert [(s.track_id, s.misses) for s in outside] == [(1, 1), (2, 0)]
