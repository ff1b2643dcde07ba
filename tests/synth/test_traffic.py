"""Actor speeds, vehicle speed cap, groups, sizing and calibrated rates of the traffic model.

Behaviour is checked on the dense ``busy`` scene, where every rule gets exercised in 60 s; the
``sunny`` rates follow [P] Sec. V-A (``docs/reconstructions.md#synthetic-scenes``).
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pytest

from omnibench.clips.synth.actors import PEDESTRIAN_SPEED, WHEELED_SPEED
from omnibench.clips.synth.layout import Intersection
from omnibench.clips.synth.presets import scene_for
from omnibench.clips.synth.rig import CameraRig
from omnibench.clips.synth.shapes import Pose
from omnibench.clips.synth.spec import PAPER_RATE_PER_MIN
from omnibench.clips.synth.traffic import Signal, Track, TrafficModel

FPS = 10.0


def _simulate(preset: str, seconds: float, seed: int = 11) -> list[Track]:
    scene = scene_for(preset)
    rng = np.random.default_rng(seed)
    site = Intersection(scene.layout, rng)
    return TrafficModel(site, scene.traffic, rng).simulate(seconds, FPS)


@pytest.fixture(scope="module")
def tracks() -> list[Track]:
    return _simulate("busy", 60.0)


def _speeds(track: Track) -> np.ndarray:
    return np.hypot(np.diff(track.x), np.diff(track.z)) * FPS


def _by_class(tracks: list[Track]) -> dict[str, list[Track]]:
    out = defaultdict(list)
    for t in tracks:
        out[t.body.cls].append(t)
    return out


def test_walking_and_wheeled_speeds(tracks: list[Track]) -> None:
    groups = _by_class(tracks)
    for cls, (lo, hi) in (("pedestrian", PEDESTRIAN_SPEED), ("wheelchair", WHEELED_SPEED)):
        assert groups[cls], cls
        for t in groups[cls]:
            assert lo <= t.body.speed <= hi
            v = _speeds(t)
            assert v.max() <= hi + 1e-6, (cls, v.max())
            moving = v[v > 0.05]
            if moving.size > 20:  # straight stretches walk at the actor's own speed
                assert np.median(moving) == pytest.approx(t.body.speed, rel=0.02)


def test_waiting_at_the_kerb_happens(tracks: list[Track]) -> None:
    walkers = [t for t in tracks if t.body.cls in ("pedestrian", "wheelchair")]
    waited = [t for t in walkers if np.sum(_speeds(t) < 1e-6) >= 20]  # stood >= 2 s
    assert len(waited) >= 3


def test_vehicle_speed_cap_and_stops(tracks: list[Track]) -> None:
    vehicles = _by_class(tracks)["vehicle"]
    assert vehicles
    cap = 70.0 / 3.6
    assert max(_speeds(t).max() for t in vehicles if len(t.x) > 1) <= cap + 1e-6
    assert any(np.sum(_speeds(t) < 0.01) >= 10 for t in vehicles)  # someone stopped at the line
    assert {t.body.subclass for t in vehicles} >= {"car", "van"}
    cyclists = _by_class(tracks)["cyclist"]
    assert max(_speeds(t).max() for t in cyclists if len(t.x) > 1) <= 6.0 + 1e-6


def test_groups_share_a_group_id(tracks: list[Track]) -> None:
    members = defaultdict(list)
    for t in tracks:
        if t.group_id is not None:
            assert t.body.cls == "pedestrian"
            members[t.group_id].append(t)
    assert members and all(len(m) >= 1 for m in members.values())
    assert any(len(m) >= 2 for m in members.values())


def test_enough_objects_per_class_within_35_m(tracks: list[Track]) -> None:
    """Each 60 s clip offers >= 25 actors per class that come within 35 m, over every 5 m bin."""
    rig = CameraRig(scene_for("sunny").camera)
    bins = defaultdict(set)
    close = defaultdict(set)
    for t in tracks:
        if np.hypot(t.x - rig.foot[0], t.z - rig.foot[1]).min() > 45.0:
            continue
        d = np.array([t.body.shape.nearest_ground_distance(Pose(x, z, h), rig.foot)
                      for x, z, h in zip(t.x, t.z, t.heading, strict=True)])
        if d.min() <= 35.0:
            close[t.body.cls].add(t.track_id)
        for b in set((d[d < 35.0] // 5).astype(int)):
            bins[t.body.cls, b].add(t.track_id)
    for cls in ("vehicle", "pedestrian", "cyclist", "wheelchair"):
        assert len(close[cls]) >= 25, (cls, len(close[cls]))
        assert all(bins[cls, b] for b in range(7)), (cls, [len(bins[cls, b]) for b in range(7)])


def test_signal_phases() -> None:
    s = Signal(18.0, 3.0, 0.0)
    assert s.phase(1.0) == ("A", 1.0)
    assert s.phase(19.0)[0] is None
    assert s.phase(22.0) == ("B", 1.0)
    assert s.phase(42.0 + 5.0) == ("A", 5.0)


def test_weather_presets_draw_their_own_traffic() -> None:
    """Same seed: sunny and cloudy hold different actors, wind replays sunny's (isolates the sway)."""
    from omnibench.clips.synth.generate import SceneRun, resolve_scene

    def first_actors(name: str) -> list[tuple[str, float]]:
        run = SceneRun(resolve_scene(scene_for(name), 2.0, None, (128, 64)), seed=4)
        return [(t.body.subclass, round(float(t.x[0]), 3)) for t in run.tracks[:10]]

    sunny = first_actors("sunny")
    assert first_actors("wind") == sunny
    assert first_actors("cloudy") != sunny


def test_sunny_arrivals_follow_the_paper_rates() -> None:
    """[P] Sec. V-A: 400 objects per class in 110 min = 3.64 arrivals per class and minute, a group counted once."""
    minutes = 20.0
    arrivals: dict[str, set] = defaultdict(set)
    for t in _simulate("sunny", minutes * 60.0, seed=3):
        if t.first_frame > 0:  # entered during the clip (not left over from the pre-roll)
            arrivals[t.body.cls].add(("group", t.group_id) if t.group_id is not None else ("track", t.track_id))
    expected = PAPER_RATE_PER_MIN * minutes
    for cls in ("vehicle", "pedestrian", "cyclist", "wheelchair"):
        n = len(arrivals[cls])
        assert abs(n - expected) <= 4 * np.sqrt(expected), (cls, n, expected)  # Poisson, 4 sigma
