"""The [S2] section's tables have [S2]'s layout, with [S2]'s own numbers beside the measured ones."""

from __future__ import annotations

from omnibench.reporting.sections.s2 import classifier_frames, track_frame


def test_a_track_table_has_s2s_rows_per_clip_and_summed() -> None:
    cell = {"camera": "still", "classifier": False,
            "clips": [{"clip_id": "still-1", "success": 3, "total": 4}, {"clip_id": "still-2", "success": 0,
                                                                          "total": 0}]}
    frame = track_frame(cell)
    assert list(frame.columns) == ["", "still-1", "still-2", "summary", "[S2] summary"]
    assert frame[""].tolist() == ["success", "fail", "total", "percentage"]
    assert frame["still-1"].tolist() == ["3", "1", "4", "75.00"]
    assert frame["still-2"].tolist() == ["0", "0", "0", "-"]
    assert frame["[S2] summary"].tolist() == ["26", "2", "28", "92.86"]
    moving = track_frame({**cell, "camera": "moving", "classifier": True})
    assert moving["[S2] summary"].tolist() == ["29", "4", "33", "87.88"]


def test_the_classifier_table_sits_beside_s2s_figures() -> None:
    rate = {"value": 0.9, "low": 0.85, "high": 0.95}
    data = {"classifier_rates": {"true_positive": rate, "true_negative": rate, "average": rate},
            "classifier": {"kept_vehicles": 9, "vehicles": 10, "dropped_others": 18, "others": 20,
                           "train_vehicles": 40, "train_others": 50}}
    accuracy, confusion = classifier_frames(data)
    assert accuracy.iloc[1].tolist() == ["[S2] Sec. IV-A", "87.5 %", "90.0 %", "88.9 %"]
    assert accuracy.iloc[0, 1] == "90.0 % [85.0, 95.0]"
    assert confusion.iloc[0].tolist() == ["vehicle", 9, 1, 10, 40]
    assert confusion.iloc[1].tolist() == ["non-vehicle", 2, 18, 20, 50]
    assert classifier_frames({"classifier_rates": {}, "classifier": None}) is None
