"""Intervals need enough independent units: none below the minimum, exact where units are;
over clips with enough of them, marked how they were made."""

from __future__ import annotations

import math

import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.model import GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job
from omnibench.evaluation.bootstrap import cell_rng
from omnibench.evaluation.detection_rate import RateCI
from omnibench.evaluation.intervals import MIN_UNITS, clopper_pearson, rate_text, unit_interval
from omnibench.evaluation.results import RunEvaluation

SETTINGS = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=500)


def test_clopper_pearson_known_answers():
    # all hits: low = (alpha / 2) ** (1 / n); none: high = 1 - (alpha / 2) ** (1 / n)
    assert clopper_pearson(5, 5, 0.95) == pytest.approx((0.025 ** 0.2, 1.0))
    assert clopper_pearson(0, 5, 0.95) == pytest.approx((0.0, 1 - 0.025 ** 0.2))
    # 5 of 10 (R binom.test(5, 10)$conf.int: 0.187086 0.812914)
    assert clopper_pearson(5, 10, 0.95) == pytest.approx((0.187086, 0.812914), abs=1e-6)
    assert all(math.isnan(v) for v in clopper_pearson(0, 0, 0.95))


@pytest.mark.parametrize("n", [1, 2, MIN_UNITS - 1])
def test_no_interval_below_the_minimum_of_units(n):
    hits, totals = np.full(n, 30), np.full(n, 30)
    assert all(math.isnan(v) for v in unit_interval(hits, totals, resamples=500, confidence=0.95,
                                                    rng=cell_rng(0, "x")))


def test_a_unanimous_sample_gets_the_exact_interval_not_a_zero_width_one():
    # every object detected in all its frames: a bootstrap of objects would give [1, 1]
    low, high = unit_interval(np.full(6, 20), np.full(6, 20), resamples=500, confidence=0.95, rng=cell_rng(0, "x"))
    assert (low, high) == pytest.approx((0.025 ** (1 / 6), 1.0))
    # one trial per unit (object level): the exact interval of the count
    assert unit_interval(np.array([1, 1, 0, 1, 1, 0]), np.ones(6, int), resamples=500, confidence=0.95,
                         rng=cell_rng(0, "x")) == pytest.approx(clopper_pearson(4, 6, 0.95))


def test_rate_text_shows_n_without_an_interval():
    assert rate_text(1.0, math.nan, math.nan, 1, "object") == "100.0 % (n = 1 object)"
    assert rate_text(0.5, math.nan, math.nan, 2, "object") == "50.0 % (n = 2 objects)"
    assert rate_text(0.85, 0.78, 0.91, 40, "object") == "85.0 % [78.0 %, 91.0 %]"
    assert rate_text(math.nan, math.nan, math.nan, 0, "object") == "-"


def _cell(build, objects: int, frames: int = 20):
    """Detection-rate cell of ``objects`` pedestrians, each detected in all its frames but the first."""
    boxes = [Box(60.0 * k, 100.0, 20, 40) for k in range(objects)]
    gt = {f: [GroundTruthObject(k + 1, "pedestrian", b, distance_m=7.0) for k, b in enumerate(boxes)]
          for f in range(frames)}
    clip = build.make_clip(gt, num_frames=frames, clip_id=f"n{objects}")
    rec = build.record({f: boxes if f else [] for f in range(frames)}, (1000, 500))
    job = evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500),
                       periodic=False, settings=SETTINGS, pixel=None, detector_label="d")
    return combine([job], SETTINGS).methods["d"].detection_rate["pedestrian"]["all"]


@pytest.mark.parametrize("objects", [1, 2])
def test_detection_rate_of_one_or_two_objects_has_no_interval(build, objects):
    cell = _cell(build, objects)
    assert cell.frame.rate == pytest.approx(19 / 20) and cell.object.rate == 1.0
    assert cell.frame.units == cell.object.units == objects
    for level in (cell.frame, cell.object):
        assert math.isnan(level.low) and math.isnan(level.high)
    unit = "object" if objects == 1 else "objects"
    assert rate_text(cell.object.rate, cell.object.low, cell.object.high, cell.object.units, "object") == \
        f"100.0 % (n = {objects} {unit})"


def test_detection_rate_of_enough_objects_has_a_proper_interval(build):
    cell = _cell(build, 8)
    assert cell.frame.units == 8
    # every object has the same ratio 19/20: exact interval over the 8 objects, not [0.95, 0.95]
    assert cell.frame.low < cell.frame.rate < cell.frame.high
    assert (cell.object.low, cell.object.high) == pytest.approx(clopper_pearson(8, 8, 0.95))


def _clip_job(build, k: int, objects: int = 6, frames: int = 20):
    """Clip ``c<k>``: ``objects`` pedestrians, all detected from frame ``3 k`` on (frame-level rate ``1 - 3k/20``)."""
    boxes = [Box(60.0 * j, 100.0, 20, 40) for j in range(objects)]
    gt = {f: [GroundTruthObject(j + 1, "pedestrian", b, distance_m=7.0) for j, b in enumerate(boxes)]
          for f in range(frames)}
    clip = build.make_clip(gt, num_frames=frames, clip_id=f"c{k}")
    rec = build.record({f: boxes if f >= 3 * k else [] for f in range(frames)}, (1000, 500))
    return evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500),
                        periodic=False, settings=SETTINGS, pixel=None, detector_label="d")


def test_detection_rate_over_enough_clips_resamples_the_clips(build, tmp_path):
    jobs = [_clip_job(build, k) for k in range(5)]
    counts = jobs[2].counts["detection_rate"]
    assert list(counts.columns[:3]) == ["clip", "object", "unit"] and set(counts["clip"]) == {"c2"}
    run = combine(jobs, SETTINGS)
    cell = run.methods["d"].detection_rate["pedestrian"]["all"]
    # clip rates 1, 0.85, 0.7, 0.55, 0.4 (every object of a clip alike): their mean 0.7 has a standard error
    # of 0.106, so a 95 % interval of about +/- 0.29 (t with 4 df); the 30 objects pooled as independent
    # units would give about +/- 0.08
    assert cell.frame.rate == pytest.approx(0.7)
    assert (cell.frame.units, cell.frame.clusters, cell.frame.interval) == (30, 5, "clustered")
    assert cell.frame.high - cell.frame.low > 0.4
    pooled_units = unit_interval(np.repeat([20, 17, 14, 11, 8], 6), np.full(30, 20), resamples=500, confidence=0.95,
                                 rng=cell_rng(0, "pooled"))
    assert pooled_units[1] - pooled_units[0] < 0.2
    # object level (detected in at least half of its frames): clips 0-3 all, clip 4 none; also clustered
    assert (cell.object.hits, cell.object.total, cell.object.interval) == (24, 30, "clustered")
    assert cell.object.low < 0.8 < cell.object.high
    # each clip alone: its 6 objects, marked as within the clip
    alone = run.by_clip["c1"]["d"].detection_rate["pedestrian"]["all"]
    assert (alone.frame.clusters, alone.frame.interval, alone.object.interval) == (1, "units", "units")
    # four clips are too few to resample: the interval over their objects, marked so
    four = combine(jobs[:4], SETTINGS).methods["d"].detection_rate["pedestrian"]["all"]
    assert (four.frame.clusters, four.frame.interval) == (4, "units")
    # metrics.json keeps the marks; files written before them read "units" (or "none" without an interval)
    loaded = RunEvaluation.load(run.save(tmp_path / "metrics.json"))
    assert loaded.methods["d"].detection_rate["pedestrian"]["all"] == cell
    old = run.to_json()
    for rc in old["methods"]["d"]["detection_rate"]["pedestrian"]["all"].values():
        del rc["clusters"], rc["interval"]
    legacy = RunEvaluation.from_json(old).methods["d"].detection_rate["pedestrian"]["all"]
    assert (legacy.frame.clusters, legacy.frame.interval) == (0, "units")
    assert (legacy.frame.low, legacy.frame.high) == (cell.frame.low, cell.frame.high)


def test_a_rate_without_an_interval_is_marked_none(build):
    cell = _cell(build, 2)
    assert cell.frame.interval == cell.object.interval == "none"
    assert RateCI(0.5, math.nan, math.nan, 1, 2, 2, interval="clustered").interval == "none"
