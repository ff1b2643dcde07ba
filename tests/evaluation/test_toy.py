"""Hand-computed known answers on the 3-object, 10-frame toy (``docs/internals.md``).

Ground truth: object 1 (pedestrian, 3 m), object 2 (vehicle, 12 m), object 3
(pedestrian, no distance) in all 10 frames. Detections miss object 1 in frames 3-4 and
object 3 in frame 7, and add one false positive in frame 5. Tracks: object 1 is track 1
in frames 0-2 and track 4 in frames 5-9 (one id switch), objects 2 and 3 are tracks 2
and 3, the false positive is track 5. Predictions sit 1 px right of the detections.

Hand computation: TP 27, FP 1 -> FP rate 1/28, 0.1 FP/frame, 60 FP/min (10 fps).
DR pedestrian 17/20, vehicle 10/10, all 27/30. MOTA = 1 - (3 FN + 1 FP + 1 IDSW)/30.
IDF1: object 1 <-> track 4 (5 frames), 2 <-> 2 (10), 3 <-> 3 (9): IDTP 24, IDFP 28 - 24,
IDFN 30 - 24, IDF1 = 48/58.
"""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import pytest

from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job

SETTINGS = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=200)


def _run(toy, settings=SETTINGS, tracker="kf"):
    clip, rec = toy
    job = evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(), image_size=(1000, 500),
                       periodic=False, settings=settings, pixel=None, detector_label="det", tracker_label=tracker)
    return job, combine([job], settings)


@pytest.mark.parametrize("rule", ["centre_in_box", "centre_distance", "iou"])
def test_toy_detection_rate_and_false_positives(toy, rule):
    settings = SETTINGS.model_copy(update={"matching": rule})
    job, run = _run(toy, settings)
    m = run.methods["det+kf"]
    dr = m.detection_rate
    assert dr["pedestrian"]["all"].frame.rate == pytest.approx(17 / 20)
    assert (dr["pedestrian"]["all"].frame.hits, dr["pedestrian"]["all"].frame.total) == (17, 20)
    assert dr["pedestrian"]["0-5"].frame.rate == pytest.approx(8 / 10)
    assert dr["pedestrian"]["unknown"].frame.rate == pytest.approx(9 / 10)
    assert dr["vehicle"]["10-15"].frame.rate == 1.0
    assert dr["all"]["all"].frame.rate == pytest.approx(27 / 30)
    assert dr["all"]["all"].object.rate == 1.0 and dr["all"]["all"].object.total == 3
    assert "5-10" not in dr["pedestrian"]
    fp = m.false_positives
    assert (fp.tp, fp.fp, fp.frames) == (27, 1, 10)
    assert fp.fp_rate == pytest.approx(1 / 28)
    assert fp.fp_per_frame == pytest.approx(0.1)
    assert fp.fp_per_minute == pytest.approx(60.0)
    assert m.localisation.recall == pytest.approx(27 / 30)
    assert m.localisation.mean_centre_error_px == 0.0


def test_toy_tracking_mota_idf1_and_paper_figures(toy):
    _, run = _run(toy)
    t = run.methods["det+kf"].tracking
    c = t.clear
    assert (c["gt"], c["matches"], c["fn"], c["fp"], c["idsw"]) == (30, 27, 3, 1, 1)
    assert c["mota"] == pytest.approx(1 - 5 / 30)
    assert (c["idtp"], c["idfp"], c["idfn"]) == (24, 4, 6)
    assert c["idf1"] == pytest.approx(48 / 58)
    assert (c["mt"], c["pt"], c["ml"]) == (3, 0, 0)
    assert t.innovation_px == pytest.approx(1.0)
    assert t.innovation_pairs == 28 - 5  # births of tracks 1, 2, 3 at frame 0, of 4 and 5 at frame 5
    assert t.matching_error_rate == 0.0 and t.associations == 27
    assert t.position_error_px == 0.0 and t.position_pairs == 27
    assert 0.0 < t.hota["hota"] <= 1.0


def test_job_is_picklable_and_match_table_is_complete(toy):
    job, _ = _run(toy)
    again = pickle.loads(pickle.dumps(job))
    assert again.counts["false_positives"].tp == job.counts["false_positives"].tp
    assert again.counts["detection_rate"].equals(job.counts["detection_rate"])
    table = job.match_table()
    assert (table["kind"] == "gt").sum() == 30
    assert (table["kind"] == "det").sum() == 28
    assert (table["kind"] == "track").sum() == 28
    assert set(table.loc[table["kind"] == "det", "status"]) == {"tp", "fp"}
    assert (table.loc[table["kind"] == "gt", "status"] == "missed").sum() == 3


def test_metrics_json_round_trip(toy, tmp_path):
    from omnibench.evaluation.results import RunEvaluation

    _, run = _run(toy)
    path = run.save(tmp_path / "metrics.json")
    back = RunEvaluation.load(path)
    assert back.methods["det+kf"].detection_rate["all"]["all"] == run.methods["det+kf"].detection_rate["all"]["all"]
    assert back.methods["det+kf"].false_positives == run.methods["det+kf"].false_positives
    assert back.to_frame().shape == run.to_frame().shape
    assert back.methods["det+kf"].timing.stages["background"].median_ms == 2.0


def test_match_table_writes_as_parquet(toy, tmp_path):
    import pandas as pd

    from omnibench import storage

    job, _ = _run(toy)
    path = storage.write_parquet(tmp_path / "matches-0.parquet", job.match_table())
    back = pd.read_parquet(path)
    assert len(back) == len(job.match_table()) and list(back.columns) == list(job.match_table().columns)


def test_empty_sides(build):
    from omnibench.camera.seam import Box
    from omnibench.clips.model import GroundTruthObject

    objects = {f: [GroundTruthObject(1, "vehicle", Box(10, 10, 20, 20), distance_m=4.0)] for f in range(3)}
    no_dets = build.record({}, (1000, 500))
    clip = build.make_clip(objects, num_frames=3)
    job = evaluate_job(clip, no_dets.detection_table(), None, no_dets.timing_table(), image_size=(1000, 500),
                       periodic=False, settings=SETTINGS, pixel=None, detector_label="d")
    m = combine([job], SETTINGS).methods["d"]
    assert m.detection_rate["vehicle"]["0-5"].frame.rate == 0.0
    assert m.false_positives.fp == 0 and math.isnan(m.false_positives.fp_rate)
    only_dets = build.record({0: [Box(1, 1, 5, 5)]}, (1000, 500),
                             per_frame_tracks={0: [(1, 0, Box(1, 1, 5, 5), None)]})
    empty = build.make_clip({}, num_frames=3)
    job = evaluate_job(empty, only_dets.detection_table(), only_dets.track_table(), only_dets.timing_table(),
                       image_size=(1000, 500), periodic=False, settings=SETTINGS, pixel=None, detector_label="d",
                       tracker_label="t")
    m = combine([job], SETTINGS).methods["d+t"]
    assert m.false_positives.fp == 1 and m.false_positives.fp_rate == 1.0
    assert math.isnan(m.detection_rate["all"]["all"].frame.rate)
    assert m.tracking.clear["fp"] == 1 and m.tracking.hota["hota"] == 0.0


def test_detector_and_tracker_labels_share_detection_rates(toy):
    settings = SETTINGS.model_copy(update={"bootstrap": 300})
    clip, rec = toy
    alone = evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500),
                         periodic=False, settings=settings, pixel=None, detector_label="det")
    both = combine([alone, _run(toy, settings)[0]], settings)
    assert set(both.methods) == {"det", "det+kf"}
    assert repr(both.methods["det"].detection_rate) == repr(both.methods["det+kf"].detection_rate)  # NaN-safe
    assert both.methods["det"].tracking is None and both.methods["det+kf"].tracking is not None


def test_stored_job_evaluation_round_trips_exactly(toy, tmp_path):
    """The JSON store (evaluation.json) gives back the same counts and match table, to the bit."""
    from omnibench.evaluation.stored import read_evaluations, write_evaluations

    job, run = _run(toy)
    path = write_evaluations(tmp_path / "evaluation.json", [job])
    (again,) = read_evaluations(path)
    assert "pickle" not in path.read_text()
    assert again.counts.keys() == job.counts.keys()
    assert again.counts["detection_rate"].equals(job.counts["detection_rate"])
    fp, fp_again = job.counts["false_positives"], again.counts["false_positives"]
    assert fp_again.tp == fp.tp and np.array_equal(fp_again.fp_frames, fp.fp_frames)
    assert again.match_table().equals(job.match_table())
    assert (again.image_size, again.frames, again.notes) == (job.image_size, job.frames, job.notes)
    as_text = lambda r: json.dumps(r.to_json(), sort_keys=True)  # noqa: E731 (NaN compares equal as text)
    assert as_text(combine([again], SETTINGS)) == as_text(run)


def test_stored_job_evaluation_without_match_tables_combines_the_same(toy, tmp_path):
    """Read for combining (no match tables decoded): the same counts and combination, an empty match table."""
    from omnibench.evaluation.stored import read_evaluations, write_evaluations

    job, run = _run(toy)
    path = write_evaluations(tmp_path / "evaluation.json", [job])
    (lean,) = read_evaluations(path, match_tables=False)
    (full,) = read_evaluations(path)
    assert len(job.match_table()) > 0 and lean.match_table().empty
    assert full.match_table().equals(job.match_table())
    assert lean.counts["detection_rate"].equals(job.counts["detection_rate"])
    assert (lean.image_size, lean.frames, lean.notes) == (job.image_size, job.frames, job.notes)
    as_text = lambda r: json.dumps(r.to_json(), sort_keys=True)  # noqa: E731 (NaN compares equal as text)
    assert as_text(combine([lean], SETTINGS)) == as_text(run)
