"""Bootstrap confidence intervals over objects (``docs/internals.md``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.model import GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job
from omnibench.evaluation.bootstrap import cell_rng, ratio_interval


def dropping_detector_run(build, seed: int, p_drop: float, objects: int, frames: int, settings: EvaluationSettings):
    """Objects laid out on a grid for ``frames`` frames; each detection dropped with probability ``p_drop``."""
    rng = np.random.default_rng(seed)
    boxes = [Box(30.0 * (k % 30), 60.0 * (k // 30), 20, 40) for k in range(objects)]
    gt = {f: [GroundTruthObject(k + 1, "pedestrian", b, distance_m=7.0) for k, b in enumerate(boxes)]
          for f in range(frames)}
    clip = build.make_clip(gt, num_frames=frames, size=(1000, 500), clip_id=f"trial{seed}")
    kept = rng.random((frames, objects)) >= p_drop
    rec = build.record({f: [b for k, b in enumerate(boxes) if kept[f, k]] for f in range(frames)}, (1000, 500))
    job = evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500),
                       periodic=False, settings=settings, pixel=None, detector_label="d")
    return combine([job], settings).methods["d"].detection_rate["pedestrian"]["5-10"]


def test_interval_is_deterministic_and_seeded():
    hits, totals = np.array([3, 5, 0, 7, 2]), np.array([5, 5, 4, 8, 6])
    a = ratio_interval(hits, totals, resamples=500, confidence=0.95, rng=cell_rng(0, "x"))
    b = ratio_interval(hits, totals, resamples=500, confidence=0.95, rng=cell_rng(0, "x"))
    c = ratio_interval(hits, totals, resamples=500, confidence=0.95, rng=cell_rng(1, "x"))
    assert a == b and a != c
    assert a[0] < hits.sum() / totals.sum() < a[1]
    assert all(math.isnan(v) for v in ratio_interval(hits, totals, resamples=0, confidence=0.95, rng=cell_rng(0, "x")))


def test_interval_resamples_objects_not_frames():
    # two objects, one always detected and one never: frame-level rate 0.5 with a wide interval;
    # resampling the 200 frames as if independent would give about +-0.07.
    low, high = ratio_interval(np.array([100, 0]), np.array([100, 100]), resamples=2000, confidence=0.95,
                               rng=cell_rng(0, "two"))
    assert low == 0.0 and high == 1.0


def test_run_intervals_are_reproducible(build):
    settings = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=300, seed=5)
    a = dropping_detector_run(build, 1, 0.3, 20, 10, settings)
    b = dropping_detector_run(build, 1, 0.3, 20, 10, settings)
    assert a == b
    assert a.frame.low <= a.frame.rate <= a.frame.high


@pytest.mark.slow
def test_ci_covers_true_detection_rate_in_at_least_90_of_100_trials(build):
    settings = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=1000, object_fraction=0.5)
    p_frame, frames_frame = 0.3, 12           # frame level: truth 1 - p = 0.7
    p_object, frames_object = 0.5, 4          # object level: P(Binomial(4, 0.5) >= 2) = 11/16
    truth_object = 11 / 16
    covered_frame = covered_object = 0
    for trial in range(100):
        cell = dropping_detector_run(build, trial, p_frame, 40, frames_frame, settings.model_copy(update={"seed": trial}))
        covered_frame += cell.frame.low <= 1 - p_frame <= cell.frame.high
        cell = dropping_detector_run(build, 1000 + trial, p_object, 60, frames_object,
                                     settings.model_copy(update={"seed": trial}))
        covered_object += cell.object.low <= truth_object <= cell.object.high
    print(f"95 % interval coverage in 100 trials: frame level {covered_frame}, object level {covered_object}")
    assert covered_frame >= 90, covered_frame
    assert covered_object >= 90, covered_object
