"""Matching rules, the ERP seam, ignored ground truth and the [P] group rule (``docs/metrics.md``)."""

from __future__ import annotations

import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.model import GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job
from omnibench.evaluation.matching import FramePairs, MatchRule, assign, frame_pair_scores, match_frame

SETTINGS = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=0)


def test_rules_on_one_frame():
    gt = np.array([[0, 0, 10, 10], [100, 0, 10, 20]], float)
    pred = np.array([[2, 1, 10, 10], [109, 10, 4, 4]], float)
    pts = pred[:, :2] + pred[:, 2:] / 2
    inb = frame_pair_scores(gt, pred, pts, MatchRule("centre_in_box"), None)
    assert inb.valid.tolist() == [[True, False], [False, False]]  # (111, 12) lies outside the 10x20 box
    dist = frame_pair_scores(gt, pred, pts, MatchRule("centre_distance"), None)
    # tau = max(5, 0.5 * diagonal): 7.07 px for the first box, 11.18 px for the second (6.3 px away)
    assert dist.valid.tolist() == [[True, False], [False, True]]
    iou = frame_pair_scores(gt, pred, pts, MatchRule("iou", iou_threshold=0.5), None)
    assert iou.iou[0, 0] == pytest.approx(72 / 128)
    assert iou.valid.tolist() == [[True, False], [False, False]]


def test_hungarian_maximises_matches_then_minimises_distance():
    gt = np.array([[0, 0, 20, 20], [15, 0, 20, 20]], float)
    pts = np.array([[16.0, 10.0], [2.0, 10.0]])  # pred 0 lies in both boxes and is closest to gt 0
    scores = frame_pair_scores(gt, np.full((2, 4), np.nan), pts, MatchRule("centre_in_box"), None)
    rows, cols = assign(scores)
    # greedy nearest matching would pair gt 0 with pred 0 and leave gt 1 unmatched
    assert sorted(zip(rows.tolist(), cols.tolist(), strict=True)) == [(0, 1), (1, 0)]


def test_seam_crossing_box_matches_detection_on_the_other_side():
    width = 1000.0
    gt = np.array([[990, 50, 30, 40]], float)  # runs across the right edge
    pred = np.array([[2, 50, 12, 40]], float)  # the part at the left edge
    pts = np.array([[8.0, 70.0]])
    for rule in ("centre_in_box", "centre_distance", "iou"):
        periodic = frame_pair_scores(gt, pred, pts, MatchRule(rule, iou_threshold=0.3), width)
        flat = frame_pair_scores(gt, pred, pts, MatchRule(rule, iou_threshold=0.3), None)
        assert periodic.valid[0, 0] and not flat.valid[0, 0], rule
    assert frame_pair_scores(gt, pred, pts, MatchRule("iou"), width).iou[0, 0] == pytest.approx(12 * 40 / (30 * 40))


@pytest.mark.parametrize("rule", [MatchRule("iou", iou_threshold=0.1), MatchRule("centre_in_box"),
                                  MatchRule("centre_distance"), MatchRule("centre_distance", distance_threshold_px=40)])
@pytest.mark.parametrize("width", [1000.0, None])
def test_frame_pairs_equal_per_frame_scores(rule, width):
    rng = np.random.default_rng(3)
    gf = np.sort(rng.integers(0, 6, 60))
    pf = np.sort(rng.integers(0, 6, 80))
    gb = np.column_stack([rng.uniform(0, 990, 60), rng.uniform(0, 400, 60), rng.uniform(5, 80, (60, 2))])
    pb = np.column_stack([rng.uniform(0, 990, 80), rng.uniform(0, 400, 80), rng.uniform(5, 80, (80, 2))])
    pts = pb[:, :2] + pb[:, 2:] / 2 + rng.normal(0, 2, (80, 2))
    seen = 0
    for f, gs, ps, sc in FramePairs(gf, pf, gb, pb, pts, rule, width).frames():
        ref = frame_pair_scores(gb[gs], pb[ps], pts[ps], rule, width, with_iou=True)
        assert (sc.valid == ref.valid).all() and (sc.inside == ref.inside).all()
        scored = np.isfinite(sc.distance_px)  # candidates; the others cannot match nor overlap
        np.testing.assert_allclose(sc.distance_px[scored], ref.distance_px[scored])
        if rule.name == "iou":  # a pair left out never overlaps
            assert (ref.iou[~scored] == 0).all()
            np.testing.assert_allclose(sc.iou, ref.iou)
        else:  # a pair left out is beyond tau: zero HOTA similarity
            tau = 40.0 if rule.distance_threshold_px else np.maximum(5, 0.5 * np.hypot(gb[gs, 2], gb[gs, 3]))[:, None]
            assert (ref.distance_px[~scored] > np.broadcast_to(tau, ref.distance_px.shape)[~scored]).all()
        assert (gf[gs] == f).all() and (pf[ps] == f).all()
        seen += 1
    assert seen == len(np.union1d(gf, pf))


def test_ignored_ground_truth_removes_matches_and_false_positives():
    gt = np.array([[0, 0, 20, 20], [100, 0, 40, 40]], float)
    ignore = np.array([False, True])
    pred = np.array([[0, 0, 20, 20], [100, 0, 40, 40], [130, 30, 4, 4], [500, 0, 10, 10]], float)
    pts = pred[:, :2] + pred[:, 2:] / 2
    fm = match_frame(frame_pair_scores(gt, pred, pts, MatchRule("centre_in_box"), None), ignore)
    assert fm.gt_rows.tolist() == [0] and fm.pred_cols.tolist() == [0]
    # pred 1 matched the ignored object; pred 2 lies in its (ignore) region; pred 3 stays a false positive
    assert fm.removed.tolist() == [False, True, True, False]


@pytest.mark.parametrize(("rule", "removed", "matched"), [
    ("region", [False, True, True, False], [0]),
    ("match", [False, True, False, False], [0]),
    ("none", [False, False, False, False], [0]),
])
def test_ignore_rules_decide_what_an_ignored_object_removes(rule, removed, matched):
    gt = np.array([[0, 0, 20, 20], [100, 0, 40, 40]], float)
    pred = np.array([[0, 0, 20, 20], [100, 0, 40, 40], [130, 30, 4, 4], [500, 0, 10, 10]], float)
    pts = pred[:, :2] + pred[:, 2:] / 2
    fm = match_frame(frame_pair_scores(gt, pred, pts, MatchRule("centre_in_box"), None), np.array([False, True]),
                     np.array(["region", rule], dtype=object))
    assert fm.removed.tolist() == removed and fm.pred_cols.tolist() == matched


def test_a_prediction_freed_by_a_rule_none_row_matches_scored_ground_truth_again():
    # one prediction between a flag-0 row (rule none) it overlaps best and a scored object
    gt = np.array([[0, 0, 20, 20], [4, 0, 20, 20]], float)
    pred = np.array([[3, 0, 20, 20]], float)
    pts = pred[:, :2] + pred[:, 2:] / 2
    scores = frame_pair_scores(gt, pred, pts, MatchRule("iou"), None)
    assert assign(scores)[0].tolist() == [1]  # the ignored row takes it first
    fm = match_frame(scores, np.array([False, True]), np.array(["region", "none"], dtype=object))
    assert (fm.gt_rows.tolist(), fm.pred_cols.tolist(), fm.removed.tolist()) == ([0], [0], [False])


def test_group_rule_counts_for_detection_rate_only(build):
    a, b = Box(100, 100, 20, 40), Box(125, 100, 20, 40)
    objects = {f: [GroundTruthObject(1, "pedestrian", a, distance_m=8.0, group_id=7),
                   GroundTruthObject(2, "pedestrian", b, distance_m=8.0, group_id=7)] for f in range(4)}
    clip = build.make_clip(objects, num_frames=4)
    one_blob = Box(100, 100, 45, 40)  # centre (122.5, 120): inside neither member's box
    rec = build.record({f: [one_blob] for f in range(4)}, (1000, 500))
    for rule, expected in ((True, 1.0), (False, 0.0)):
        settings = SETTINGS.model_copy(update={"group_rule": rule})
        job = evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500),
                           periodic=False, settings=settings, pixel=None, detector_label="d")
        m = combine([job], settings).methods["d"]
        assert m.detection_rate["pedestrian"]["5-10"].frame.rate == expected
        assert m.false_positives.fp == 4  # the group detection stays unmatched one-to-one
        assert m.localisation.matches == 0


def test_ground_truth_is_scaled_to_the_detector_image(build):
    objects = {0: [GroundTruthObject(1, "vehicle", Box(200, 100, 40, 20))]}
    clip = build.make_clip(objects, num_frames=1, size=(1000, 500))
    rec = build.record({0: [Box(100, 50, 20, 10)]}, (500, 250))
    job = evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(500, 250), periodic=False,
                       settings=SETTINGS.model_copy(update={"matching": "iou"}), pixel=None, detector_label="d")
    loc = job.counts["localisation"]
    assert loc.matches == 1 and loc.iou_sum == pytest.approx(1.0)


def test_distance_from_camera_geometry_and_metres_position_error(build):
    from omnibench.camera.ground import GroundGeometry

    size = (1280, 640)
    geom = GroundGeometry(3.0, size)
    row = float(geom.row_of_distance(12.0))  # a box whose bottom edge lies at 12 m
    box = Box(600, row + 0.5 - 30, 20, 30)
    objects = {f: [GroundTruthObject(1, "pedestrian", box)] for f in range(3)}
    clip = build.make_clip(objects, num_frames=3, size=size, projection="equirect")
    clip.info = type(clip.info)(**{**{k: getattr(clip.info, k) for k in clip.info.__dataclass_fields__},
                                    "camera": {"height_m": 3.0}})
    moved = box.shifted(4.0)
    rec = build.record({f: [moved] for f in range(3)}, size, periodic=True,
                       per_frame_tracks={f: [(1, 0, moved, None)] for f in range(3)})
    job = evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(), image_size=size,
                       periodic=True, settings=SETTINGS, pixel=None, detector_label="d", tracker_label="t")
    m = combine([job], SETTINGS).methods["d+t"]
    assert m.detection_rate["pedestrian"]["10-15"].frame.total == 3
    t = m.tracking
    assert t.position_error_px == pytest.approx(4.0)
    # 4 px of longitude at 12 m: 4 / 1280 * 2 pi * 12 m, about 0.236 m (chord ~ arc)
    assert t.position_error_m == pytest.approx(4 / 1280 * 2 * np.pi * 12.0, rel=1e-3)


def test_fragments_of_a_detected_object_are_duplicates_not_false_positives(build):
    car = Box(100, 100, 60, 30)
    objects = {f: [GroundTruthObject(1, "vehicle", car, distance_m=12.0)] for f in range(5)}
    clip = build.make_clip(objects, num_frames=5)
    # per frame: the car in two blobs (both centres inside its box) and one blob on empty road
    dets = {f: [Box(100, 100, 28, 30), Box(132, 100, 28, 30), Box(400, 300, 10, 10)] for f in range(5)}
    rec = build.record(dets, (1000, 500))
    job = evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500),
                       periodic=False, settings=SETTINGS, pixel=None, detector_label="d")
    fp = combine([job], SETTINGS).methods["d"].false_positives
    assert (fp.tp, fp.duplicates, fp.fp) == (5, 5, 5)
    assert fp.fp_rate == pytest.approx(5 / 15)  # detections on no object over all detections
    assert fp.fp_rate_one_to_one == pytest.approx(10 / 15)  # strict one-to-one: the fragment is false too
    statuses = job.match_table().query("kind == 'det'")["status"].value_counts().to_dict()
    assert statuses == {"tp": 5, "duplicate": 5, "fp": 5}
