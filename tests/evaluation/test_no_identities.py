"""Clips without track ids (``docs/metrics.md``): intervals over blocks of frames, no object level, tracking without ids.

Known-variance cases: a per-box Bernoulli process independent across boxes and frames, where
the frame bootstrap must give the binomial interval width, and a process whose hits are shared
by every box of a run of frames, where the block bootstrap must give the width of the run-level
binomial and the old box-level interval is several times too narrow (+/- 0.7 points on a real clip).
"""

from __future__ import annotations

import math
from statistics import NormalDist

import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.model import GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job
from omnibench.evaluation.intervals import clopper_pearson
from omnibench.evaluation.notes import IDENTITY_METRICS, NO_OBJECTS
from omnibench.evaluation.results import metric_table
from omnibench.evaluation.units import block_frames

SIZE = (1000, 500)
BOXES = [Box(50.0 + 200.0 * k, 200.0, 30, 60) for k in range(4)]
Z = NormalDist().inv_cdf(0.975)


def _run(build, hit: np.ndarray, *, fps: float, ids: bool = False, resamples: int = 2000):
    """Evaluate a clip whose box ``k`` of frame ``f`` is detected when ``hit[f, k]``."""
    frames = hit.shape[0]
    gt = {f: [GroundTruthObject(k + 1 if ids else None, "pedestrian", b) for k, b in enumerate(BOXES)]
          for f in range(frames)}
    clip = build.make_clip(gt, num_frames=frames, size=SIZE, fps=fps, has_track_ids=ids, clip_id="noids")
    rec = build.record({f: [b for k, b in enumerate(BOXES) if hit[f, k]] for f in range(frames)}, SIZE)
    settings = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=resamples, matching="iou")
    job = evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=SIZE, periodic=False,
                       settings=settings, pixel=None, detector_label="d")
    return combine([job], settings)


def test_block_length_is_one_second_of_frames(build):
    assert block_frames(build.make_clip({}, num_frames=5, fps=30.0, has_track_ids=False).info) == 30
    assert block_frames(build.make_clip({}, num_frames=5, fps=0.5, has_track_ids=False).info) == 1
    assert block_frames(build.make_clip({}, num_frames=5, fps=30.0).info) is None  # ids: the units are objects


def test_frame_bootstrap_matches_the_binomial_width_on_independent_frames(build):
    # fps 1: a block is one frame. Boxes independent across boxes and frames: Var(rate) = p (1 - p) / (4 N)
    rng = np.random.default_rng(17)
    hit = rng.random((1500, 4)) < 0.8
    cell = _run(build, hit, fps=1.0).methods["d"].detection_rate["pedestrian"]["all"]
    p = hit.mean()
    assert cell.frame.rate == pytest.approx(p)
    assert cell.frame.units == cell.frame.frame_blocks == 1500
    expected = 2 * Z * math.sqrt(p * (1 - p) / hit.size)
    assert cell.frame.high - cell.frame.low == pytest.approx(expected, rel=0.12)


def test_block_bootstrap_matches_the_run_level_width_on_correlated_frames(build):
    # fps 10: 10-frame blocks. Every box of a 10-frame run shares one Bernoulli(0.8) outcome, so the rate
    # is the mean of 180 independent runs: Var(rate) = p (1 - p) / 180, not p (1 - p) / 7200 boxes
    rng = np.random.default_rng(7)
    runs = rng.random(180) < 0.8
    hit = np.repeat(np.repeat(runs, 10)[:, None], 4, axis=1)
    run = _run(build, hit, fps=10.0)
    cell = run.methods["d"].detection_rate["pedestrian"]["all"]
    p = runs.mean()
    assert cell.frame.rate == pytest.approx(p) and cell.frame.units == 180
    width = cell.frame.high - cell.frame.low
    assert width == pytest.approx(2 * Z * math.sqrt(p * (1 - p) / runs.size), rel=0.12)
    # the old interval treated every box as an independent object: exact binomial over 7200 boxes
    old_low, old_high = clopper_pearson(int(hit.sum()), hit.size, 0.95)
    assert old_high - old_low < 0.25 * width


def test_no_object_level_rate_without_ids(build):
    rng = np.random.default_rng(3)
    run = _run(build, rng.random((60, 4)) < 0.7, fps=10.0, resamples=200)
    m = run.methods["d"]
    cell = m.detection_rate["pedestrian"]["all"]
    assert cell.object.total == 0 and math.isnan(cell.object.rate) and cell.object_level_withheld
    table = metric_table(run)
    held = table[table["withheld"] != ""]
    assert set(held["metric"]) == {"detection rate (object) pedestrian all", "detection rate (object) all all",
                                   "detection rate (object) pedestrian unknown", "detection rate (object) all unknown"}
    assert set(held["withheld"]) == {NO_OBJECTS}
    reported = set(table[table["withheld"] == ""]["metric"])
    assert "detection rate (frame) pedestrian all" in reported and not reported & set(held["metric"])
    assert any(n == f"noids: object-level detection rate not reported: {NO_OBJECTS}" for n in m.notes)
    assert any("blocks of consecutive frames instead of objects" in n for n in m.notes)
    rows = run.to_frame()
    pedestrian = set(rows[rows["cls"] == "pedestrian"]["section"])
    assert "detection_rate.frame" in pedestrian and "detection_rate.object" not in pedestrian


def test_clips_with_ids_keep_object_units(build):
    rng = np.random.default_rng(3)
    cell = _run(build, rng.random((60, 4)) < 0.7, fps=10.0, ids=True, resamples=200) \
        .methods["d"].detection_rate["pedestrian"]["all"]
    assert cell.frame.units == 4 and cell.frame.frame_blocks == 0 and cell.object.total == 4
    assert not cell.object_level_withheld


def _toy_without_ids(toy, build, clip_id="toy"):
    clip, rec = toy
    gt = {f: [GroundTruthObject(None, o.cls, o.box, distance_m=o.distance_m) for o in objs]
          for f, objs in clip.ground_truth.items()}
    return build.make_clip(gt, num_frames=clip.info.num_frames, has_track_ids=False, clip_id=clip_id), rec


def _tracked(*clips_and_records, bootstrap=0):
    settings = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=bootstrap)
    jobs = [evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(), image_size=(1000, 500),
                         periodic=False, settings=settings, pixel=None, detector_label="d", tracker_label="t")
            for clip, rec in clips_and_records]
    return combine(jobs, settings)


def test_tracking_without_ids_keeps_the_innovation_and_position_errors(toy, build):
    with_ids = _tracked(toy).methods["d+t"].tracking
    run = _tracked(_toy_without_ids(toy, build))
    t = run.methods["d+t"].tracking
    # |p_pred - p_det| and |p_est - GT centre| need no identities: the same numbers as with ids
    assert t.innovation_px == pytest.approx(with_ids.innovation_px) and t.innovation_pairs == with_ids.innovation_pairs
    assert t.position_error_px == pytest.approx(with_ids.position_error_px)
    assert t.position_pairs == with_ids.position_pairs > 0
    assert t.clear == {} and t.hota == {} and math.isnan(t.matching_error_rate) and t.associations == 0
    assert t.skipped_clips == ["toy"] and IDENTITY_METRICS in t.note
    table = metric_table(run)
    rows = table[table["method"] == "d+t"].set_index("metric")
    assert rows.loc["tracking: innovation_px", "withheld"] == ""
    assert rows.loc["tracking: innovation_px", "value"] == pytest.approx(with_ids.innovation_px)
    for name in ("tracking: clear.mota", "tracking: clear.idf1", "tracking: clear.idsw", "tracking: hota.assa",
                 "tracking: matching_error_rate"):
        assert rows.loc[name, "withheld"] == IDENTITY_METRICS and math.isnan(rows.loc[name, "value"])
    assert rows.index.is_unique


def test_a_clip_without_ids_beside_one_with_ids(toy, build):
    """Identity metrics come from the clip with ids alone; the innovation and object-free units pool both."""
    alone = _tracked(toy, bootstrap=100).methods["d+t"]
    mixed = _tracked(toy, _toy_without_ids(toy, build, clip_id="noids"), bootstrap=100).methods["d+t"]
    t = mixed.tracking
    assert t.clear == alone.tracking.clear and t.hota == alone.tracking.hota
    assert t.matching_error_rate == alone.tracking.matching_error_rate and t.skipped_clips == ["noids"]
    assert t.innovation_pairs == 2 * alone.tracking.innovation_pairs
    assert t.position_pairs == 2 * alone.tracking.position_pairs
    cell = mixed.detection_rate["all"]["all"]
    # 3 objects of the clip with ids, one 1 s block (10 frames at 10 fps) of the other; object level: the 3 objects
    assert (cell.frame.units, cell.frame.frame_blocks, cell.object.total) == (4, 1, 3)
    assert cell.frame.total == 2 * alone.detection_rate["all"]["all"].frame.total
    assert cell.object == alone.detection_rate["all"]["all"].object and not cell.object_level_withheld
