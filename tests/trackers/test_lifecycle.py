"""Track lifecycle (trackers/base.py ``Lifecycle``, RECON): confirmation after n_init, deletion after max_coast.

Known answer: N objects plus K clutter detections per frame, uniform over a W x H image.
A clutter detection starts a tentative track; it is confirmed only if clutter falls into
its search region in each of the next ``n_init - 1`` frames (a tentative track dies at its
first miss), with probability ``q_k = 1 - (1 - a_k / (W H))^K`` for a region of area
``a_k`` after ``k`` associations. Confirmations per frame ``c = K prod_k q_k``; a confirmed
clutter track lives ``L = (max_coast + 1) / (1 - q_last)`` frames on average (it coasts,
and clutter may feed it again). By Little's law the mean number of live clutter tracks
is ``c L``: the live tracks stay near ``N + c L``.
"""

import math

import numpy as np
import pytest
from scipy.stats import poisson

from omnibench import registry
from omnibench.errors import OmnibenchError
from omnibench.trackers.base import Lifecycle
from omnibench.trackers.scenarios import matched_ids, point_stream, run, with_clutter
from tests.trackers.conftest import clip_info

W, H = 1280, 640
CLUTTER_PER_FRAME = 20
FRAMES = 300
MAX_COAST = 5
PATHS = {
    1: lambda t: (100.0 + 4.0 * t, 200.0),
    2: lambda t: (900.0 - 3.0 * t, 420.0),
    3: lambda t: (400.0, 300.0 + 0.5 * t),
    4: lambda t: (1100.0 + 5.0 * t, 500.0 - 0.3 * t),
}


def _gate_areas(name: str, n_init: int) -> list[float]:
    """Search-region area (px²) of a clutter track (10 px boxes) after k = 1 .. n_init - 1 associations."""
    if name == "paper_kalman":  # birth gate 60 px half-size while hits < 2, then 15 px (boxes are smaller)
        return [(2 * 60.0) ** 2 if k < 2 else (2 * 15.0) ** 2 for k in range(1, n_init)]
    return [math.pi * 30.0**2] * (n_init - 1)  # s3_multi: centre distance <= 30 px


def expected_clutter_tracks(name: str, n_init: int, clutter: int = CLUTTER_PER_FRAME) -> float:
    """``c L``: the mean number of live confirmed clutter tracks (module docstring)."""
    q = [1.0 - (1.0 - a / (W * H)) ** clutter for a in _gate_areas(name, n_init)]
    rate = clutter * float(np.prod(q))
    life = (MAX_COAST + 1) / (1.0 - q[-1])
    return rate * life


def _live_counts(name: str, n_init: int):
    objects = list(point_stream(PATHS, FRAMES, noise_px=0.7, box_px=(20.0, 24.0), seed=1))
    frames = with_clutter(objects, CLUTTER_PER_FRAME, seed=2)
    tracker = registry.trackers.create(name, {"n_init": n_init, "max_coast": MAX_COAST})
    tracker.reset(clip_info((W, H)))
    states = run(tracker, frames)
    return frames, states, np.array([len(s) for s in states])


@pytest.mark.parametrize("name", ["paper_kalman", "s3_multi"])
def test_live_tracks_stay_bounded_by_the_objects_plus_the_clutter_confirmation_rate(name):
    frames, states, live = _live_counts(name, n_init=3)
    expected = expected_clutter_tracks(name, 3)
    assert 0.2 < expected < 2.0  # the scene makes clutter confirmations rare but not absent
    excess = live[10:] - len(PATHS)
    assert excess.mean() <= 1.5 * expected
    assert excess.max() <= poisson.ppf(1 - 1e-4, expected)
    # the objects stay reported: from their third detection on, a confirmed track takes each object's detection
    # in nearly every frame (now and then clutter nearer to the prediction is taken instead)
    per_frame = matched_ids(frames, states)
    for oid in PATHS:
        ids = [m.get(oid) for m in per_frame[2:]]
        assert ids.count(None) <= 0.03 * len(ids)


@pytest.mark.parametrize("name", ["paper_kalman", "s3_multi"])
def test_reporting_every_track_from_birth_carries_every_clutter_detection(name):
    """n_init = 1 (the ``docs/reconstructions.md#search-region`` lifecycle): every clutter detection is a track that coasts max_coast frames."""
    _, _, live = _live_counts(name, n_init=1)
    excess = live[10:] - len(PATHS)
    assert excess.mean() > 0.6 * CLUTTER_PER_FRAME * (MAX_COAST + 1)
    assert excess.mean() > 50 * expected_clutter_tracks(name, 3)


@pytest.mark.parametrize("name", ["paper_kalman", "s3_multi"])
def test_a_track_is_reported_from_its_n_init_th_detection_and_dies_after_max_coast(name):
    for n_init in (1, 2, 4):
        frames = list(point_stream({1: lambda t: (500.0 + 3 * t, 300.0) if t < 20 else None}, 30, box_px=(16, 16)))
        tracker = registry.trackers.create(name, {"n_init": n_init, "max_coast": 3})
        tracker.reset(clip_info())
        states = run(tracker, frames)
        alive = [[(s.track_id, s.misses) for s in f] for f in states]
        assert alive[: n_init - 1] == [[]] * (n_init - 1)
        assert alive[n_init - 1: 20] == [[(1, 0)]] * (21 - n_init)
        assert alive[20:24] == [[(1, k)] for k in range(1, 4)] + [[]]


@pytest.mark.parametrize("name", ["paper_kalman", "s3_multi"])
def test_a_tentative_track_dies_at_its_first_miss(name):
    # detected in frames 0, 1, then missed in 2, then seen again from 3: the first track never reaches n_init = 3
    path = {1: lambda t: None if t == 2 else (500.0 + 3 * t, 300.0)}
    tracker = registry.trackers.create(name, {"n_init": 3})
    tracker.reset(clip_info())
    states = run(tracker, point_stream(path, 10, box_px=(16, 16)))
    assert states[:5] == [[], [], [], [], []]  # frames 3, 4: the new track is still tentative
    assert [s.age for s in states[5]] == [2] and [s.track_id for s in states[5]] == [1]


def test_lifecycle_rule():
    life = Lifecycle(n_init=3, max_coast=2)
    assert [life.confirmed(h) for h in (1, 2, 3, 4)] == [False, False, True, True]
    assert life.alive(2, 0) and not life.alive(2, 1)  # tentative: no miss allowed
    assert life.alive(3, 2) and not life.alive(3, 3)  # confirmed: up to max_coast misses
    assert life.alive(3, 10, max_coast=10) and not life.alive(3, 11, max_coast=10)


@pytest.mark.parametrize("name", ["paper_kalman", "s3_multi"])
def test_lifecycle_parameters_are_typed_and_bounded(name):
    params = {p.name: p for p in registry.trackers.get(name).params}
    assert (params["n_init"].default, params["max_coast"].default) == (3, 5)
    for bad in ({"n_init": 0}, {"max_coast": -1}, {"n_init": 2.5}):
        with pytest.raises(OmnibenchError, match=next(iter(bad))):
            registry.trackers.validate(name, bad)
