"""Motion state of annotated objects: the ground rule, the box rule and waiting times (``docs/formats.md``)."""

from __future__ import annotations

import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.model import ClipInfo, GroundTruthObject
from omnibench.clips.motion import (
    BOX_MOVING_RATE,
    MOVING_SPEED_MPS,
    box_motion_state,
    ground_motion_state,
    waiting_times,
    with_motion_state,
)

FPS = 10.0


def test_waiting_times_known_answer() -> None:
    frames = np.arange(8)
    moving = np.array([False, False, True, True, False, False, False, True])
    # stood from the first frame (plus 0.5 s before it), moved, stood three frames, moved
    assert waiting_times(frames, moving, FPS, still_before_s=0.5).tolist() == pytest.approx(
        [0.6, 0.7, 0.0, 0.0, 0.1, 0.2, 0.3, 0.0])


def test_waiting_time_counts_frames_not_samples_across_a_gap() -> None:
    frames = np.array([0, 1, 5, 9])
    moving = np.array([True, False, False, False])
    assert waiting_times(frames, moving, FPS).tolist() == pytest.approx([0.0, 0.1, 0.5, 0.9])


def test_ground_rule_on_a_stop_and_go_track() -> None:
    """1 s at 1.4 m/s, 3 s standing, 1 s at 1.4 m/s: moving, then waiting 0.1 ... 3 s, then moving."""
    v = np.r_[np.full(10, 1.4), np.zeros(30), np.full(10, 1.4)] / FPS
    x = np.r_[0.0, np.cumsum(v)][:-1]
    moving, waiting = ground_motion_state(x, np.zeros_like(x), FPS)
    assert moving[:10].all() and moving[-9:].all()
    assert not moving[12:39].any()
    assert waiting[38] == pytest.approx(2.8) and waiting[:10].max() == 0.0
    assert np.all(np.diff(waiting[12:39]) == pytest.approx(0.1))


def test_ground_rule_threshold_and_stand_still_before_the_track() -> None:
    slow = np.arange(20) * (0.9 * MOVING_SPEED_MPS / FPS)
    fast = np.arange(20) * (1.1 * MOVING_SPEED_MPS / FPS)
    assert not ground_motion_state(slow, np.zeros(20), FPS)[0].any()
    assert ground_motion_state(fast, np.zeros(20), FPS)[0].all()
    moving, waiting = ground_motion_state(np.zeros(3), np.zeros(3), FPS, still_before_s=4.0)
    assert not moving.any() and waiting.tolist() == pytest.approx([4.1, 4.2, 4.3])
    one = ground_motion_state(np.zeros(1), np.zeros(1), FPS)
    assert one[0].tolist() == [False] and one[1].tolist() == pytest.approx([0.1])


def _box_track(xs: np.ndarray, size: float = 20.0) -> np.ndarray:
    return np.stack([xs, np.full(xs.size, 100.0), np.full(xs.size, size), np.full(xs.size, size)], axis=1)


def test_box_rule_known_answer() -> None:
    """A 20 px box stands 2 s, moves 10 px per frame (5 sizes/s) for 2 s, stands 2 s."""
    xs = np.r_[np.full(20, 50.0), 50.0 + 10.0 * np.arange(1, 21), np.full(20, 250.0)]
    moving, waiting, known = box_motion_state(np.arange(60), _box_track(xs), FPS, None)
    assert known.all()
    assert not moving[:15].any() and moving[20:40].all() and not moving[46:].any()
    assert waiting[14] == pytest.approx(1.5)  # stood since its first annotation: 15 frames
    last_move = int(np.flatnonzero(moving)[-1])
    assert waiting[59] == pytest.approx((59 - last_move) / FPS)


def test_box_rule_threshold_jitter_growth_and_seam() -> None:
    rng = np.random.default_rng(0)
    jitter = 50.0 + rng.uniform(-0.5, 0.5, 40)  # +-2.5 % of a 20 px box
    assert not box_motion_state(np.arange(40), _box_track(jitter), FPS, None)[0].any()
    rate = 2 * BOX_MOVING_RATE  # sizes per second, as pure growth of the box (walking at the camera)
    sizes = 20.0 * (1 + rate / FPS) ** np.arange(40)
    growing = np.stack([np.full(40, 50.0), np.full(40, 100.0), sizes, sizes], axis=1)
    growing[:, :2] -= sizes[:, None] / 2  # centre fixed
    assert box_motion_state(np.arange(40), growing, FPS, None)[0][5:-5].all()
    across = (630.0 + 10.0 * np.arange(20)) % 640.0  # crosses the seam of a 640 px ERP frame
    periodic = box_motion_state(np.arange(20), _box_track(across), FPS, 640.0)
    assert periodic[0].all() and periodic[2].all()


def test_box_rule_single_annotation_is_unknown() -> None:
    moving, waiting, known = box_motion_state(np.array([5, 40]), _box_track(np.array([1.0, 300.0])), FPS, None)
    assert not known.any()


def test_clip_fill_by_box_rule_and_clips_without_ids() -> None:
    info = ClipInfo("c", FPS, (640, 320), 30, "perspective")
    gt = {k: (GroundTruthObject(1, "pedestrian", Box(50.0, 100.0, 20.0, 20.0)),
              GroundTruthObject(2, "vehicle", Box(100.0 + 10.0 * k, 50.0, 20.0, 20.0))) for k in range(30)}
    gt[29] = gt[29] + (GroundTruthObject(3, "cyclist", Box(5.0, 5.0, 5.0, 5.0)),)  # one frame only
    filled = with_motion_state(info, gt)
    standing, driving = filled[20][0], filled[20][1]
    assert standing.moving is False and standing.waiting_s == pytest.approx(2.1)
    assert driving.moving is True and driving.waiting_s == 0.0
    assert filled[29][2].moving is None and filled[29][2].waiting_s is None
    assert with_motion_state(info, filled) is filled  # carries a state already: unchanged
    no_ids = ClipInfo("d", FPS, (640, 320), 30, "perspective", has_track_ids=False)
    anonymous = {k: (GroundTruthObject(None, "other", Box(50.0, 100.0, 20.0, 20.0)),) for k in range(30)}
    assert with_motion_state(no_ids, anonymous) is anonymous
