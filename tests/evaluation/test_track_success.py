"""Known answers of [S2]'s per-object track success (``docs/s2.md``, Track success)."""

from __future__ import annotations

import pandas as pd

from omnibench.evaluation.track_success import TrackSuccess, track_success


def _gt(objects: dict[int, tuple[str, range]]) -> pd.DataFrame:
    rows = []
    for key, (cls, frames) in objects.items():
        for f in frames:
            rows.append({"frame": f, "object": key, "cls": cls, "ignore": False, "x": 10.0 * key + f, "y": 20.0,
                         "w": 8.0, "h": 6.0, "moving": float("nan") if key == 3 else 1.0})
    return pd.DataFrame(rows)


def _tracks(follow: dict[int, list[tuple[int, int]]]) -> pd.DataFrame:
    rows = []
    for key, spans in follow.items():
        for f, track_id in spans:
            rows.append({"frame": f, "track_id": track_id, "est_x": 10.0 * key + f + 4.0, "est_y": 23.0})
    return pd.DataFrame(rows)


def test_one_track_for_most_of_its_life_is_a_success_and_a_switch_halfway_a_failure() -> None:
    gt = _gt({1: ("vehicle", range(0, 20)), 2: ("vehicle", range(0, 20)), 3: ("vehicle", range(0, 20)),
              4: ("pedestrian", range(0, 20)), 5: ("vehicle", range(0, 5))})
    tracks = _tracks({1: [(f, 7) for f in range(2, 20)],                      # one track, 18 of 20 frames
                      2: [(f, 8 if f < 8 else 9) for f in range(0, 20)],     # switches: 8 and 12 frames
                      3: [(f, 10) for f in range(0, 9)],                      # lost after 9 of 20 frames
                      4: [(f, 11) for f in range(20)]})                       # not a vehicle: not counted
    assert track_success(gt, tracks, None) == TrackSuccess(2, 1)  # objects 1 and 2 (12 >= 10) succeed, 3 fails
    assert track_success(gt, tracks, None, share=0.7) == TrackSuccess(1, 2)
    assert track_success(gt, tracks, None, min_frames=5) == TrackSuccess(2, 2)  # object 5, untracked, counts


def test_no_tracks_fail_every_object_and_a_position_across_the_seam_follows() -> None:
    gt = _gt({1: ("vehicle", range(0, 12))})
    assert track_success(gt, _tracks({}).reindex(columns=["frame", "track_id", "est_x", "est_y"]), None) == \
        TrackSuccess(0, 1)
    wrapped = _tracks({1: [(f, 3) for f in range(12)]})
    wrapped["est_x"] = wrapped["est_x"] - 100.0  # the same points one period to the left
    assert track_success(gt, wrapped, 100.0) == TrackSuccess(1, 0)
    assert track_success(gt, wrapped, None) == TrackSuccess(0, 1)


def test_frames_standing_still_are_not_part_of_a_moving_objects_life() -> None:
    gt = _gt({1: ("vehicle", range(0, 30))})
    gt.loc[gt["frame"] >= 12, "moving"] = 0.0  # waits from frame 12 on: 12 moving frames
    tracks = _tracks({1: [(f, 4) for f in range(0, 8)]})  # followed in 8 of them
    assert track_success(gt, tracks, None) == TrackSuccess(1, 0)
    gt.loc[gt["frame"] >= 5, "moving"] = 0.0  # 5 moving frames: too few to count
    assert track_success(gt, tracks, None) == TrackSuccess(0, 0)
