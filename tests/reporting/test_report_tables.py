"""Tidy tables and position differences: known answers on hand-made values."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from omnibench.evaluation.families.false_positives import wilson_interval
from omnibench.records import DETECTION_COLUMNS, TRACK_COLUMNS
from omnibench.reporting.positions import UNMATCHED, position_differences, track_classes


@pytest.mark.parametrize(("hits", "total", "expected"), [
    (0, 10, (0.0, 0.27753)),  # Wilson 95 %: upper bound z^2 / (n + z^2)
    (5, 10, (0.23659, 0.76341)),
    (81, 86, (0.87102, 0.97491)),  # by hand: centre 0.92297, half-width 0.05195
])
def test_wilson_interval_known_answers(hits, total, expected):
    lo, hi = wilson_interval(hits, total, 0.95)
    assert (lo, hi) == pytest.approx(expected, abs=5e-5)


def test_wilson_interval_of_nothing_is_nan():
    assert all(math.isnan(v) for v in wilson_interval(0, 0, 0.95))


def _tables():
    det = pd.DataFrame([
        {"frame": 1, "det": 0, "cx": 2.0, "cy": 50.0}, {"frame": 2, "det": 0, "cx": 6.0, "cy": 50.0},
        {"frame": 2, "det": 1, "cx": 100.0, "cy": 20.0}, {"frame": 3, "det": 0, "cx": 103.0, "cy": 24.0},
    ])
    det = det.reindex(columns=list(DETECTION_COLUMNS)).fillna(0).astype(DETECTION_COLUMNS)
    tracks = pd.DataFrame([
        {"frame": 1, "track_id": 1, "pred_x": 198.0, "pred_y": 50.0, "det": 0},  # across the seam: 4 px
        {"frame": 2, "track_id": 1, "pred_x": 3.0, "pred_y": 46.0, "det": 0},  # 3-4-5: 5 px
        {"frame": 2, "track_id": 2, "pred_x": np.nan, "pred_y": np.nan, "det": 1},  # born: no prediction
        {"frame": 3, "track_id": 2, "pred_x": 100.0, "pred_y": 20.0, "det": 0},  # 5 px
        {"frame": 3, "track_id": 1, "pred_x": 9.0, "pred_y": 50.0, "det": -1},  # coasting: no detection
        {"frame": 9, "track_id": 1, "pred_x": 9.0, "pred_y": 50.0, "det": 0},  # not a scored frame
    ])
    tracks = tracks.reindex(columns=list(TRACK_COLUMNS)).astype({c: t for c, t in TRACK_COLUMNS.items()
                                                                  if c in ("frame", "track_id", "det")})
    matches = pd.DataFrame([
        {"kind": "gt", "frame": 1, "object": 11, "cls": "cyclist"},
        {"kind": "gt", "frame": 2, "object": 12, "cls": "vehicle"},
        {"kind": "track", "frame": 1, "track_id": 1, "object": 11},
        {"kind": "track", "frame": 2, "track_id": 1, "object": 11},
        {"kind": "track", "frame": 3, "track_id": 1, "object": 12},
        {"kind": "track", "frame": 2, "track_id": 2, "object": -1},
        {"kind": "track", "frame": 3, "track_id": 2, "object": -1},
    ]).astype({"track_id": "Int64", "object": "Int64"})
    return tracks, det, matches


def test_position_differences_known_answer_across_the_seam():
    tracks, det, matches = _tables()
    out = position_differences(tracks, det, matches, width=200.0)
    assert list(zip(out["track_id"], out["frame"], strict=True)) == [(1, 1), (1, 2), (2, 3)]
    assert out["diff_px"].to_numpy() == pytest.approx([4.0, 5.0, 5.0])
    assert list(out["cls"]) == ["cyclist", "cyclist", UNMATCHED]
    flat = position_differences(tracks, det, matches, width=None)
    assert flat["diff_px"].iloc[0] == pytest.approx(196.0)  # without the seam the short way is not taken


def test_track_class_is_the_majority_object_class():
    _, _, matches = _tables()
    classes = track_classes(matches)
    assert classes.to_dict() == {1: "cyclist"}
