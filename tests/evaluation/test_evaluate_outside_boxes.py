"""``omnibench evaluate`` scores a result box entirely outside the image as ``run`` scores a detector's box.

The box matches no ground truth, so it is one more false positive, in the detection family's ``fp`` and in
CLEAR's; before, ``evaluate`` refused the file while the run path scored the same box (``docs/metrics.md``,
false_positives). The run path is :func:`omnibench.evaluation.api.evaluate_job` on a run's own record tables.
"""

from __future__ import annotations

import json

import pytest

from omnibench.camera.seam import Box
from omnibench.cli import main
from omnibench.clips.model import GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job

SIZE = (1000, 500)
FRAMES = 10
GT = {f: [(1, 100.0, 100.0, 20.0, 40.0), (2, 300.0, 100.0, 20.0, 40.0)] for f in range(FRAMES)}
#: the result: both objects found in every frame (0-based frames), ids unchanged
RESULT = {f: [(1, 101.0, 100.0, 20.0, 40.0), (2, 300.0, 101.0, 20.0, 40.0)] for f in range(FRAMES)}
OUTSIDE = {"right of the image": (77, 99999.0, 100.0, 20.0, 40.0), "above the image": (77, 10.0, -90.0, 20.0, 40.0)}


def counts(metrics: dict) -> tuple[int, int, int, int]:
    m = next(iter(metrics["methods"].values()))
    clear = m["tracking"]["clear"]
    return m["false_positives"]["fp"], clear["fp"], clear["predictions"], clear["matches"]


def evaluate_files(tmp_path, extra: tuple | None) -> dict:
    gt = tmp_path / "seq" / "gt" / "gt.txt"
    gt.parent.mkdir(parents=True, exist_ok=True)
    gt.write_text("".join(f"{f + 1},{i},{x},{y},{w},{h},1,1,1\n" for f, rows in GT.items() for i, x, y, w, h in rows))
    rows = {f: list(r) for f, r in RESULT.items()}
    if extra is not None:
        rows[4].append(extra)
    pred = tmp_path / "pred.txt"
    pred.write_text("".join(f"{f + 1},{i},{x},{y},{w},{h},1,-1,-1,-1\n" for f, r in rows.items() for i, x, y, w, h in r))
    out = tmp_path / "metrics.json"
    main(["evaluate", "--gt", str(gt), "--pred", str(pred), "--size", f"{SIZE[0]}x{SIZE[1]}", "-o", str(out),
          "--overwrite"])
    return json.loads(out.read_text())


def evaluate_records(build, extra: tuple | None) -> dict:
    objects = {f: [GroundTruthObject(i, "pedestrian", Box(x, y, w, h)) for i, x, y, w, h in rows]
               for f, rows in GT.items()}
    clip = build.make_clip(objects, num_frames=FRAMES, size=SIZE, fps=30.0)
    rows = {f: list(r) for f, r in RESULT.items()}
    if extra is not None:
        rows[4].append(extra)
    dets = {f: [Box(x, y, w, h) for _, x, y, w, h in r] for f, r in rows.items()}
    tracks = {f: [(i, j, Box(x, y, w, h), None) for j, (i, x, y, w, h) in enumerate(r)] for f, r in rows.items()}
    rec = build.record(dets, SIZE, per_frame_tracks=tracks)
    settings = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0)
    job = evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(), image_size=SIZE,
                       periodic=False, settings=settings, pixel=None, detector_label="d", tracker_label="t")
    return json.loads(json.dumps(combine([job], settings).to_json()))


@pytest.mark.parametrize("where", sorted(OUTSIDE))
def test_a_box_outside_the_image_is_one_more_false_positive(tmp_path, capsys, build, where):
    base = counts(evaluate_files(tmp_path, None))
    assert base == (0, 0, 20, 20)
    scored = counts(evaluate_files(tmp_path, OUTSIDE[where]))
    assert scored == (1, 1, 21, 20)
    assert scored == counts(evaluate_records(build, OUTSIDE[where]))  # what a run scores for the same box
    capsys.readouterr()
