"""Issue-15 acceptance on a clip of the main job (``configs/sunny.yaml``: sunny, seed 1, 60 s): live tracks of
proposed + paper_kalman against 2 x the annotated objects + 10 (tests/trackers/live_tracks.py)."""

from __future__ import annotations

import numpy as np
import pytest

import omnibench
from omnibench.clips.synth.generate import scene_ground_truth
from omnibench.clips.synth.presets import scene_for
from tests.trackers.live_tracks import annotated_counts, live_track_excess

SEED, SECONDS = 1, 60.0
CONFIG = {
    "name": "live_tracks",
    "clips": [{"synthetic": "sunny", "seed": SEED, "seconds": SECONDS}],
    "detectors": [{"name": "proposed"}],
    "trackers": [{"name": "paper_kalman", "detectors": ["proposed"]},
                 {"name": "paper_kalman", "label": "every_track", "params": {"n_init": 1}, "detectors": ["proposed"]}],
    "evaluation": {"bootstrap": 50},
    "report": {"formats": []},
}


@pytest.fixture(scope="module")
def excess(tmp_path_factory) -> dict[str, np.ndarray]:
    """Per-frame excess ``live - (2 annotated + 10)`` of the default tracker and of one reporting every track."""
    tmp = tmp_path_factory.mktemp("live_tracks")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("OMNIBENCH_CACHE", str(tmp / "cache"))
        outcome = omnibench.run(CONFIG, workers=1, run_dir=tmp / "run", quiet=True)
    results = omnibench.open_run(outcome.run_dir)
    (clip_id,) = results.jobs["clip_id"].unique()
    truth = scene_ground_truth(scene_for("sunny"), SEED, seconds=SECONDS)
    frames = range(max(truth) + 1)
    return {tracker: live_track_excess(results.table(clip_id, "proposed", "tracks", tracker=tracker),
                                       annotated_counts(truth), frames)
            for tracker in ("paper_kalman", "every_track")}


@pytest.mark.slow
def test_confirmation_carries_fewer_live_tracks_than_reporting_every_track(excess):
    assert excess["paper_kalman"].max() < excess["every_track"].max()
    assert (excess["paper_kalman"] > 0).sum() < (excess["every_track"] > 0).sum()


@pytest.mark.slow
def test_live_tracks_stay_within_twice_the_annotated_objects_plus_ten(excess):
    worst = excess["paper_kalman"]
    assert worst.max() <= 0, f"live tracks exceed 2 x annotated + 10 by {worst.max()} at frame {worst.argmax()}"
