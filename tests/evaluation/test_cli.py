"""``omnibench evaluate --gt GT --pred PRED`` (``docs/internals.md``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from omnibench.cli import main
from omnibench.evaluation.results import RunEvaluation

REPO = Path(__file__).resolve().parents[2]


def write_toy_mot(tmp_path: Path) -> tuple[Path, Path]:
    """Two pedestrians over 10 frames; the result misses one box, adds a false positive, switches an id."""
    gt = tmp_path / "seq" / "gt" / "gt.txt"
    gt.parent.mkdir(parents=True)
    gt.write_text("".join(f"{f},1,100,100,20,40,1,1,1\n{f},2,300,100,20,40,1,1,1\n" for f in range(1, 11)))
    rows = []
    for f in range(1, 11):
        if f != 4:
            rows.append(f"{f},1,101,100,20,40,1,-1,-1,-1")
        rows.append(f"{f},{2 if f < 6 else 9},300,101,20,40,1,-1,-1,-1")
    rows.append("7,50,700,300,20,40,1,-1,-1,-1")
    pred = tmp_path / "trk.txt"
    pred.write_text("\n".join(rows) + "\n")
    return gt, pred


def test_evaluate_two_files_without_frames(tmp_path, capsys):
    gt, pred = write_toy_mot(tmp_path)
    out = tmp_path / "metrics.json"
    main(["evaluate", "--gt", str(gt), "--pred", str(pred), "--size", "1000x500", "-o", str(out)])
    text = capsys.readouterr().out
    assert "recall 95.0% (19/20 instances)" in text
    # 1 / (19 + 1); the 10 frames at the default 30 fps are one block of 1 s: one unit, no interval
    assert "FP/(TP+FP) 5.0 % (n = 1 frame block), " in text
    assert "MOTA 85.0%" in text       # 1 - (1 FN + 1 FP + 1 IDSW) / 20
    assert "tracking_scope: all" in text
    # two objects are too few for an interval: the rate is shown with n
    assert "detection rate pedestrian: 95.0 % (n = 2 objects) frame-level, 100.0 % (n = 2 objects) object-level" \
        in text
    run = RunEvaluation.load(out)
    m = run.methods["pred+tracks"]
    assert m.tracking.clear["idsw"] == 1 and m.false_positives.fp == 1
    # at 1 fps every frame is a block: 35 % of the resamples of the 10 blocks miss frame 7
    main(["evaluate", "--gt", str(gt), "--pred", str(pred), "--size", "1000x500", "--fps", "1", "-o", str(out),
          "--overwrite"])
    assert "FP/(TP+FP) 5.0 % [0.0 %, " in capsys.readouterr().out
    fp = RunEvaluation.load(out).methods["pred+tracks"].false_positives
    assert (fp.fp_rate_units, fp.fp_rate_clusters, fp.fp_rate_interval) == (10, 1, "units")


def test_evaluate_on_a_partial_annotation_scores_annotated_objects_only(tmp_path, capsys):
    """The toy's two pedestrians plus three unannotated movers tracked in every frame (ids 60-62)."""
    gt, pred = write_toy_mot(tmp_path)
    movers = [f"{f},{60 + k},{500 + 100 * k},350,20,40,1,-1,-1,-1" for f in range(1, 11) for k in range(3)]
    pred.write_text(pred.read_text() + "\n".join(movers) + "\n")
    out = tmp_path / "metrics.json"
    main(["evaluate", "--gt", str(gt), "--pred", str(pred), "--size", "1000x500", "--not-exhaustive", "-o", str(out)])
    text = capsys.readouterr().out
    assert "MOTA 90.0%" in text   # 1 - (1 FN + 0 FP + 1 IDSW) / 20: the 31 boxes on no annotated object left out
    assert "tracking_scope: annotated_only (31 track boxes on no annotated object left out)" in text
    assert "false-positive rate not reported" in text
    tracking = RunEvaluation.load(out).methods["pred+tracks"].tracking
    assert (tracking.tracking_scope, tracking.dropped_predictions, tracking.clear["fp"]) == ("annotated_only", 31, 0)


def test_malformed_result_file_is_one_line_error(tmp_path, capsys):
    gt, pred = write_toy_mot(tmp_path)
    pred.write_text("1,1,100,100,20,40,1,-1,-1,-1\n2,1,abc,100,20,40,1,-1,-1,-1\n")
    with pytest.raises(SystemExit) as exc:
        main(["evaluate", "--gt", str(gt), "--pred", str(pred), "--size", "1000x500"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {pred}:2") and "\n" not in err


def test_bad_size_is_reported(tmp_path, capsys):
    gt, pred = write_toy_mot(tmp_path)
    with pytest.raises(SystemExit):
        main(["evaluate", "--gt", str(gt), "--pred", str(pred), "--size", "big"])
    assert "error: --size: expected WxH" in capsys.readouterr().err


@pytest.mark.data
def test_mot360_is_not_exhaustive_so_no_false_positive_rate(tmp_path, capsys, data_root):
    gt_file = data_root / "mot360_demo" / "gt_mot.txt"
    rows = []
    for line in gt_file.read_text().splitlines():
        f, _, x, y, w, h = line.split(",")[:6]
        if int(f) % 10:  # every tenth frame missed
            rows.append(f"{f},1,{(float(x) + 2) % 1280},{y},{w},{h},1,-1,-1,-1")
    pred = tmp_path / "pred.txt"
    pred.write_text("\n".join(rows) + "\n")
    main(["evaluate", "--gt", str(REPO / "annotations" / "mot360_demo.yaml"), "--pred", str(pred)])
    text = capsys.readouterr().out
    assert "false-positive rate not reported: annotation is not exhaustive" in text
    assert "FP/(TP+FP)" not in text
    assert "recall 90.2% (405/449 instances)" in text  # 44 frames dropped; boxes moved across the seam match
    assert "mean centre error 2.00 px" in text
    assert "detection rate pedestrian: 90.2 % (n = 1 object) frame-level" in text  # one object: no interval


@pytest.mark.parametrize(("extra_row", "message"), [
    ("11,1,101,100,20,40,1,-1,-1,-1", "1 rows are past the clip's last frame 10 (frames 11..11, 1-based)"),
])
def test_result_rows_that_cannot_be_scored_are_refused_not_dropped(tmp_path, capsys, extra_row, message):
    """Before, such rows vanished and the metrics equalled those of a file without them."""
    gt, pred = write_toy_mot(tmp_path)
    pred.write_text(pred.read_text() + extra_row + "\n")
    with pytest.raises(SystemExit) as exc:
        main(["evaluate", "--gt", str(gt), "--pred", str(pred), "--size", "1000x500"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {pred}: ") and message in err and "\n" not in err


def test_a_ground_truth_box_outside_the_image_names_its_line(tmp_path, capsys):
    gt, pred = write_toy_mot(tmp_path)
    gt.write_text(gt.read_text() + "3,7,5000,100,20,40,1,1,1\n")
    with pytest.raises(SystemExit) as exc:
        main(["evaluate", "--gt", str(gt), "--pred", str(pred), "--size", "1000x500"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {gt}:21 (frame 3): box (5000.0, 100.0, 20.0, 40.0) lies entirely outside the "
                          "1000x500 image")


def test_evaluate_accepts_every_matching_rule_of_the_settings(tmp_path, capsys):
    from typing import get_args

    from omnibench.evaluation.params import MatchingName

    gt, pred = write_toy_mot(tmp_path)
    assert "box_overlap" in get_args(MatchingName)
    for rule in get_args(MatchingName):
        out = tmp_path / f"{rule}.json"
        main(["evaluate", "--gt", str(gt), "--pred", str(pred), "--size", "1000x500", "--matching", rule,
              "-o", str(out)])
        assert RunEvaluation.load(out).settings.matching == rule
    capsys.readouterr()
