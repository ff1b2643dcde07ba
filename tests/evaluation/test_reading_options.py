"""Known answers of the evaluation options the readings of [P] need: ``box_overlap`` matching and ``gt_margin_px``."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.model import GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job
from omnibench.evaluation.ground_truth import grow_boxes
from omnibench.evaluation.matching import FramePairs, MatchRule, assign, frame_pair_scores

SETTINGS = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=0)


def test_box_overlap_accepts_any_overlap_and_refuses_touching_or_apart_boxes():
    gt = np.array([[0, 0, 10, 10]], float)
    pred = np.array([[9, 9, 10, 10],      # a 1 x 1 corner in common: IoU 1/199
                     [10, 0, 10, 10],     # touching along an edge: no area in common
                     [50, 50, 10, 10],    # far away
                     [np.nan] * 4], float)  # no box
    pts = np.array([[14, 14], [15, 5], [55, 55], [5, 5]], float)
    s = frame_pair_scores(gt, pred, pts, MatchRule("box_overlap"), None)
    assert s.iou[0].tolist() == pytest.approx([1 / 199, 0.0, 0.0, 0.0])
    assert s.valid.tolist() == [[True, False, False, False]]
    # the same pair fails IoU >= 0.5 and centre-in-box (centre (14, 14) outside the box)
    assert not frame_pair_scores(gt, pred, pts, MatchRule("iou", iou_threshold=0.5), None).valid[0, 0]
    assert not frame_pair_scores(gt, pred, pts, MatchRule("centre_in_box"), None).valid[0, 0]


def test_box_overlap_prefers_the_larger_iou_one_to_one():
    gt = np.array([[0, 0, 20, 20], [30, 0, 20, 20]], float)
    pred = np.array([[5, 0, 20, 20],     # IoU 15/25 with gt 0, 0 with gt 1 (it ends at 25)
                     [18, 0, 20, 20]], float)  # IoU 2/38 with gt 0, 8/32 with gt 1
    pts = pred[:, :2] + pred[:, 2:] / 2
    s = frame_pair_scores(gt, pred, pts, MatchRule("box_overlap"), None)
    rows, cols = assign(s)
    assert sorted(zip(rows.tolist(), cols.tolist(), strict=True)) == [(0, 0), (1, 1)]
    one = frame_pair_scores(gt[:1], pred, pts, MatchRule("box_overlap"), None)
    r, c = assign(one)
    assert (r.tolist(), c.tolist()) == ([0], [0])  # the larger IoU wins when both overlap one box


def test_box_overlap_across_the_erp_seam():
    width = 1000.0
    gt = np.array([[995, 50, 10, 40]], float)  # runs across the right edge to x = 5
    pred = np.array([[0, 50, 6, 40]], float)
    pts = np.array([[3.0, 70.0]])
    assert frame_pair_scores(gt, pred, pts, MatchRule("box_overlap"), width).valid[0, 0]
    assert not frame_pair_scores(gt, pred, pts, MatchRule("box_overlap"), None).valid[0, 0]
    assert frame_pair_scores(gt, pred, pts, MatchRule("box_overlap"), width).iou[0, 0] == pytest.approx(5 / 11)


@pytest.mark.parametrize("width", [1000.0, None])
def test_frame_pairs_equal_per_frame_scores_for_box_overlap(width):
    rng = np.random.default_rng(5)
    gf, pf = np.sort(rng.integers(0, 5, 50)), np.sort(rng.integers(0, 5, 70))
    gb = np.column_stack([rng.uniform(0, 990, 50), rng.uniform(0, 400, 50), rng.uniform(5, 80, (50, 2))])
    pb = np.column_stack([rng.uniform(0, 990, 70), rng.uniform(0, 400, 70), rng.uniform(5, 80, (70, 2))])
    pts = pb[:, :2] + pb[:, 2:] / 2
    rule = MatchRule("box_overlap")
    for _, gs, ps, sc in FramePairs(gf, pf, gb, pb, pts, rule, width).frames():
        ref = frame_pair_scores(gb[gs], pb[ps], pts[ps], rule, width)
        assert (sc.valid == ref.valid).all()
        np.testing.assert_allclose(sc.iou, ref.iou)


def test_box_overlap_counts_a_detection_offset_by_its_shadow(build):
    person = Box(100, 100, 20, 40)
    objects = {f: [GroundTruthObject(1, "pedestrian", person, distance_m=8.0)] for f in range(4)}
    clip = build.make_clip(objects, num_frames=4)
    offset = Box(112, 130, 30, 30)  # blob of the lower body and its shadow: centre (127, 145) outside the box
    rec = build.record({f: [offset] for f in range(4)}, (1000, 500))
    rates = {}
    for rule in ("centre_in_box", "iou", "box_overlap"):
        settings = SETTINGS.model_copy(update={"matching": rule})
        job = evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500),
                           periodic=False, settings=settings, pixel=None, detector_label="d")
        m = combine([job], settings).methods["d"]
        rates[rule] = (m.detection_rate["pedestrian"]["5-10"].frame.rate, m.false_positives.fp)
    assert rates == {"centre_in_box": (0.0, 4), "iou": (0.0, 4), "box_overlap": (1.0, 0)}


def _table(rows, angle=0.0):
    x, y, w, h = np.array(rows, float).T
    return pd.DataFrame({"x": x, "y": y, "w": w, "h": h, "distance_m": np.arange(len(x), dtype=float),
                         "angle_deg": np.full(len(x), angle)})


def test_grow_boxes_clips_vertically_and_wraps_across_the_seam():
    gt = _table([[100, 50, 20, 40],     # inside: 8 px on every side
                 [300, 3, 20, 40],      # near the top: clipped at y = 0
                 [400, 480, 20, 15],    # near the bottom of a 500-high image: clipped at 500
                 [4, 100, 10, 10],      # near the left edge: wraps to the right edge
                 [995, 100, 10, 10]])   # already across the seam
    grown = grow_boxes(gt, 8.0, (1000, 500), periodic=True)
    expect = [[92, 42, 36, 56], [292, 0, 36, 51], [392, 472, 36, 28], [996, 92, 26, 26], [987, 92, 26, 26]]
    np.testing.assert_allclose(grown[["x", "y", "w", "h"]].to_numpy(), expect)
    assert grown["distance_m"].tolist() == gt["distance_m"].tolist()  # the object's distance is unchanged
    flat = grow_boxes(gt, 8.0, (1000, 500), periodic=False)  # a perspective image is clipped on every side
    np.testing.assert_allclose(flat[["x", "y", "w", "h"]].to_numpy()[3], [0, 92, 22, 26])
    # a box already past the right edge keeps its annotated extent (grown boxes never shrink)
    np.testing.assert_allclose(flat[["x", "y", "w", "h"]].to_numpy()[4], [987, 92, 18, 26])
    assert grow_boxes(gt, 0.0, (1000, 500), periodic=True) is gt


def test_grow_boxes_keeps_a_box_wider_than_the_image_at_most_the_width_and_never_shrinks():
    gt = _table([[10, -5, 990, 20]])  # almost the whole ERP width, poking above the top
    grown = grow_boxes(gt, 8.0, (1000, 500), periodic=True)
    x, y, w, h = grown[["x", "y", "w", "h"]].to_numpy()[0]
    assert w == 1000 and h == 28 and y == -5  # width capped at W, the annotated top kept
    assert x == pytest.approx(5.0)  # centred on the annotated box: 505 - 500


def test_gt_margin_matches_a_detection_just_outside_the_annotated_box_for_every_rule(build):
    car = Box(200, 100, 40, 20)
    objects = {f: [GroundTruthObject(1, "vehicle", car, distance_m=12.0)] for f in range(3)}
    clip = build.make_clip(objects, num_frames=3, size=(1000, 500), projection="equirect")
    halo = Box(241, 100, 10, 20)  # starts 1 px right of the annotated box: no overlap, centre (246, 110) outside
    rec = build.record({f: [halo] for f in range(3)}, (1000, 500), periodic=True)
    for rule, update in (("centre_in_box", {}), ("iou", {"iou_threshold": 0.05}), ("box_overlap", {})):
        rates = []
        for margin in (0.0, 8.0):
            settings = SETTINGS.model_copy(update={"matching": rule, "gt_margin_px": margin, **update})
            job = evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500),
                               periodic=True, settings=settings, pixel=None, detector_label="d")
            m = combine([job], settings).methods["d"]
            rates.append(m.detection_rate["vehicle"]["10-15"].frame.rate)
            gt_rows = job.match_table().query("kind == 'gt'")
            assert gt_rows["distance_m"].tolist() == [12.0] * 3  # the distance bin does not move
            if margin:  # the grown box 192-248 x 92-128 holds the halo's centre and 7 of its 10 columns
                assert gt_rows[["x", "y", "w", "h"]].iloc[0].tolist() == [192.0, 92.0, 56.0, 36.0]
                assert gt_rows["iou"].iloc[0] == pytest.approx(140 / (56 * 36 + 200 - 140))
        assert rates == [0.0, 1.0], rule


def test_settings_validate_the_new_options():
    import pydantic

    assert EvaluationSettings(matching="box_overlap").matching == "box_overlap"
    assert EvaluationSettings().gt_margin_px == 0.0
    with pytest.raises(pydantic.ValidationError):
        EvaluationSettings(gt_margin_px=-1)
    with pytest.raises(pydantic.ValidationError):
        EvaluationSettings(matching="overlap")
