"""Intervals need enough independent units (issue 22 acceptance 3): none below the minimum, exact where units are."""

from __future__ import annotations

import math

import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.model import GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job
from omnibench.evaluation.bootstrap import cell_rng
from omnibench.evaluation.intervals import MIN_UNITS, clopper_pearson, rate_text, unit_interval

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
