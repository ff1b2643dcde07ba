"""Paper-condition presets, the motion state of the synthetic truth and the lighting record (``docs/metrics.md``)."""

from __future__ import annotations

from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from omnibench.clips.formats.native import read_native
from omnibench.clips.model import ClipInfo
from omnibench.clips.motion import MOVING_SPEED_MPS, with_motion_state
from omnibench.clips.synth.generate import generate_clip, scene_ground_truth
from omnibench.clips.synth.lightmeter import EVENT_THRESHOLD
from omnibench.clips.synth.presets import PRESETS, STRESS_PRESETS, describe, scene_for
from omnibench.clips.synth.spec import PAPER_RATE_PER_MIN

FPS = 10.0


def test_paper_presets_state_their_conditions_and_stress_presets_exist() -> None:
    assert set(STRESS_PRESETS) == {"sunny_clouds", "busy", "wind", "rain", "dusk"} and set(STRESS_PRESETS) < set(PRESETS)
    summaries = describe()
    for name in ("sunny", "cloudy"):
        scene = scene_for(name)
        t = scene.traffic
        assert t.vehicles_per_min == t.pedestrians_per_min == t.cyclists_per_min == t.wheelchairs_per_min \
            == PAPER_RATE_PER_MIN == pytest.approx(400 / 110, abs=0.005)
        assert t.max_vehicle_kmh <= 70 and scene.lighting.cloud_shadows == 0
        assert "400 objects per class in 110 min" in summaries[name] and "3.64 vehicles" in summaries[name]
    for name in STRESS_PRESETS:
        assert summaries[name].startswith("stress:")
    assert scene_for("sunny_clouds").lighting.cloud_shadows > 0
    assert scene_for("busy").traffic.vehicles_per_min > 5 * PAPER_RATE_PER_MIN


@pytest.fixture(scope="module")
def sunny_truth() -> dict:
    return scene_ground_truth(scene_for("sunny"), 1, seconds=40.0, size=(256, 128))


def test_synthetic_truth_carries_the_motion_state(sunny_truth: dict) -> None:
    per_track: dict[int, list[tuple[int, bool, float]]] = defaultdict(list)
    for frame, objects in sunny_truth.items():
        for o in objects:
            assert o.moving is not None and o.waiting_s is not None and o.waiting_s >= 0
            speed = float(np.hypot(*o.ground_velocity))
            if abs(speed - MOVING_SPEED_MPS) > 1e-3:  # velocities are stored rounded to 1e-4
                assert o.moving == (speed > MOVING_SPEED_MPS), (frame, o.track_id, speed)
            if o.moving:
                assert o.waiting_s == 0.0
            per_track[o.track_id].append((frame, o.moving, o.waiting_s))
    waited = 0
    for samples in per_track.values():
        for (f0, m0, w0), (f1, m1, w1) in zip(samples[:-1], samples[1:], strict=True):
            if f1 == f0 + 1 and not m0 and not m1:  # standing on: the wait grows by one frame
                assert w1 == pytest.approx(w0 + 1 / FPS, abs=2e-4)
        waited += max(w for _, _, w in samples) > 3.0
    assert waited >= 1  # someone waits at the kerb or a red light for more than 3 s


def test_lighting_events_during_cloud_transits_and_none_in_sunny(tmp_path: Path) -> None:
    counts = {}
    for name in ("sunny", "sunny_clouds"):
        path = generate_clip(scene_for(name), tmp_path / name, seed=1, seconds=60.0, fps=2.0, size=(128, 64))
        clip = read_native(path)
        c = clip.frame_conditions
        assert c is not None and len(c) == clip.info.num_frames == 120
        assert c.window_frames == 2 and c.threshold == EVENT_THRESHOLD
        assert np.array_equal(c.lighting_event, c.light_change > c.threshold)
        counts[name] = int(c.lighting_event.sum())
        if name == "sunny":
            assert float(c.light_change.max()) < EVENT_THRESHOLD / 5  # slow daylight drift only
    assert counts["sunny"] == 0 and counts["sunny_clouds"] >= 5


@pytest.mark.slow
def test_box_rule_agrees_with_the_ground_rule_on_synthetic_truth() -> None:
    """The rule for real clips (box motion) reproduces the simulation's state on most boxes (full resolution)."""
    truth = scene_ground_truth(scene_for("sunny"), 2, seconds=30.0)
    stripped = {f: tuple(replace(o, moving=None, waiting_s=None) for o in objs) for f, objs in truth.items()}
    derived = with_motion_state(ClipInfo("s", FPS, (1280, 640), 300, "equirect"), stripped)
    pairs = [(a.moving, b.moving) for f in truth for a, b in zip(truth[f], derived[f], strict=True)
             if not a.ignore and b.moving is not None]
    assert len(pairs) > 1000
    assert {a for a, _ in pairs} == {True, False}  # both states occur
    assert np.mean([a == b for a, b in pairs]) >= 0.9
