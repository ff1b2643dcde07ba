"""Two targets crossing head-on (``docs/reconstructions.md#search-region``: 6 px/frame, 0.7 px noise, 15 px gate, 50 seeded runs)."""

import dataclasses

import pytest

from omnibench.trackers.paper_kalman import PaperKalmanTracker
from omnibench.trackers.scenarios import head_on_scene, head_on_survival, identities_survive, run


@pytest.mark.parametrize("gate_shape", ["rectangle", "ellipse"])
@pytest.mark.parametrize("mode", ["kalman", "paper"])
@pytest.mark.parametrize("assignment", ["greedy", "global"])
def test_direction_veto_keeps_identities_in_49_of_50_runs(mode, assignment, gate_shape):
    kept = head_on_survival(
        lambda: PaperKalmanTracker(mode=mode, assignment=assignment, gate_shape=gate_shape, gate_px=15.0))
    assert kept >= 49


@pytest.mark.parametrize("mode", ["kalman", "paper"])
def test_literal_paper_direction_is_measured_and_loses_to_the_veto(mode, record_property, capsys):
    literal = head_on_survival(lambda: PaperKalmanTracker(mode=mode, candidate_rule="paper_direction"))
    veto = head_on_survival(lambda: PaperKalmanTracker(mode=mode))
    record_property(f"paper_direction_kept_{mode}", literal)
    with capsys.disabled():
        print(f"\nhead-on, mode={mode}: paper_direction kept identities in {literal}/50 runs, direction_veto in {veto}/50")
    assert 0 <= literal <= 50
    # ``docs/reconstructions.md#search-region``: the other object ahead on the track's own line also lies "in the track's direction"
    assert literal < veto


def test_identity_check_detects_a_swap():
    frames = head_on_scene(seed=0)
    states = run(PaperKalmanTracker(), frames)
    assert identities_survive(frames, states, before=27, after=33)
    swapped = [[dataclasses.replace(s, track_id=3 - s.track_id) if t >= 33 else s for s in frame]
               for t, frame in enumerate(states)]
    assert not identities_survive(frames, swapped, before=27, after=33)
