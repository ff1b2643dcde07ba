"""Tracking metrics on a partially annotated clip: tracks on unlabelled movers are left out."""

from __future__ import annotations

import pytest

from omnibench.camera.seam import Box
from omnibench.clips.model import GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job
from omnibench.evaluation.results import RunEvaluation

FRAMES = 10
A, B = Box(100, 100, 20, 40), Box(300, 100, 20, 40)
#: Three people nobody annotated, walking along the bottom of the image.
MOVERS = [Box(500 + 100 * k, 350, 20, 40) for k in range(3)]
#: A second track on A in frame 5: its box overlaps A, its centre lies outside (matches nothing).
SPLIT = Box(112, 120, 20, 40)


def scene(build, *, exhaustive: bool, with_movers: bool = True, clip_id: str = "partial"):
    """2 annotated and 3 unannotated movers: track 1 follows A in every frame, track 2 follows B in frames
    0-7 (lost in 8-9), tracks 3-5 follow the unannotated movers in every frame, track 6 is a split on A in frame 5."""
    gt = {f: [GroundTruthObject(1, "pedestrian", A, distance_m=8.0),
              GroundTruthObject(2, "pedestrian", B, distance_m=8.0)] for f in range(FRAMES)}
    clip = build.make_clip(gt, num_frames=FRAMES, exhaustive=exhaustive, clip_id=clip_id)
    dets, tracks = {}, {}
    for f in range(FRAMES):
        boxes = [A] + ([B] if f < 8 else []) + (MOVERS if with_movers else []) + ([SPLIT] if f == 5 else [])
        ids = [1] + ([2] if f < 8 else []) + ([3, 4, 5] if with_movers else []) + ([6] if f == 5 else [])
        dets[f] = boxes
        tracks[f] = [(tid, k, box, None) for k, (tid, box) in enumerate(zip(ids, boxes, strict=True))]
    return clip, build.record(dets, (1000, 500), per_frame_tracks=tracks)


def evaluate(clip, rec, matching: str = "centre_in_box"):
    settings = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=0, matching=matching)
    job = evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(), image_size=(1000, 500),
                       periodic=False, settings=settings, pixel=None, detector_label="det", tracker_label="kf")
    return combine([job], settings).methods["det+kf"]


@pytest.mark.parametrize("matching", ["centre_in_box", "iou"])
def test_tracks_on_unannotated_movers_are_dropped_with_known_answers(build, matching):
    m = evaluate(*scene(build, exhaustive=False), matching)
    t = m.tracking
    assert (t.tracking_scope, t.annotated_only_clips, t.dropped_predictions) == ("annotated_only", ["partial"], 30)
    c = t.clear
    # 20 GT boxes, 18 matched, 2 missed (B in frames 8-9), 1 false (the split on A), no switch
    assert (c["gt"], c["matches"], c["fn"], c["fp"], c["idsw"]) == (20, 18, 2, 1, 0)
    assert c["mota"] == pytest.approx(1 - 3 / 20)
    assert c["idf1"] == pytest.approx(2 * 18 / (2 * 18 + 1 + 2))
    assert any("tracking_scope: annotated_only" in n and "30 track boxes dropped" in n for n in m.notes)


def test_exhaustive_clip_counts_every_track(build):
    c = evaluate(*scene(build, exhaustive=True)).tracking.clear
    assert (c["fp"], c["matches"]) == (31, 18)
    assert c["mota"] == pytest.approx(1 - 33 / 20)


def test_annotated_only_equals_the_exhaustive_score_without_the_movers(build):
    partial = evaluate(*scene(build, exhaustive=False)).tracking
    without = evaluate(*scene(build, exhaustive=True, with_movers=False)).tracking
    assert partial.clear == without.clear
    assert partial.hota == without.hota
    assert without.tracking_scope == "all" and without.dropped_predictions == 0
    # [P]'s figures do not depend on the scope
    assert partial.matching_error_rate == without.matching_error_rate


def test_scope_round_trips_through_metrics_json(build, tmp_path):
    clip, rec = scene(build, exhaustive=False)
    settings = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=0)
    job = evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(), image_size=(1000, 500),
                       periodic=False, settings=settings, pixel=None, detector_label="det", tracker_label="kf")
    run = combine([job], settings)
    data = run.to_json()["methods"]["det+kf"]["tracking"]
    assert data["tracking_scope"] == "annotated_only" and data["dropped_predictions"] == 30
    loaded = RunEvaluation.load(run.save(tmp_path / "metrics.json"))
    back = loaded.methods["det+kf"].tracking
    assert (back.tracking_scope, back.annotated_only_clips, back.dropped_predictions, back.clear) == \
        ("annotated_only", ["partial"], 30, run.methods["det+kf"].tracking.clear)


def test_console_table_shows_n_and_the_scope(build):
    from omnibench.runner.summary import headline_rows, scope_lines

    clip, rec = scene(build, exhaustive=False)
    settings = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=200)
    job = evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(), image_size=(1000, 500),
                       periodic=False, settings=settings, pixel=None, detector_label="det", tracker_label="kf")
    run = combine([job], settings)
    row = next(r for r in headline_rows(run) if r[0] == "det+kf")
    assert "90.0 % (n = 2 objects)" in row    # 18 of 20 instances; two objects give no interval
    assert "0.850" in row                     # MOTA on the annotated objects
    assert scope_lines(run) == ["det+kf: MOTA, IDF1, HOTA on annotated objects only (partial: annotation not "
                                "exhaustive; 30 track boxes elsewhere left out)"]


def test_metrics_written_before_the_scope_existed_load_as_all_tracks(build):
    clip, rec = scene(build, exhaustive=True)
    settings = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=0)
    job = evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(), image_size=(1000, 500),
                       periodic=False, settings=settings, pixel=None, detector_label="det", tracker_label="kf")
    data = combine([job], settings).to_json()
    for key in ("tracking_scope", "annotated_only_clips", "dropped_predictions"):
        del data["methods"]["det+kf"]["tracking"][key]
    for level in ("frame", "object"):
        del data["methods"]["det+kf"]["detection_rate"]["all"]["all"][level]["units"]
    old = RunEvaluation.from_json(data).methods["det+kf"]
    assert (old.tracking.tracking_scope, old.tracking.annotated_only_clips, old.tracking.dropped_predictions) == \
        ("all", [], 0)
    assert old.detection_rate["all"]["all"].frame.units == 0


def test_an_exhaustive_and_a_partial_clip_pool_as_mixed_scope(build):
    settings = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=0)
    jobs = []
    for exhaustive, clip_id in ((True, "full"), (False, "partial")):
        clip, rec = scene(build, exhaustive=exhaustive, clip_id=clip_id)
        jobs.append(evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(),
                                 image_size=(1000, 500), periodic=False, settings=settings, pixel=None,
                                 detector_label="det", tracker_label="kf"))
    t = combine(jobs, settings).methods["det+kf"].tracking
    assert (t.tracking_scope, t.annotated_only_clips, t.dropped_predictions) == ("mixed", ["partial"], 30)
    assert t.clear["fp"] == 31 + 1   # every track on the exhaustive clip, the split only on the partial one
