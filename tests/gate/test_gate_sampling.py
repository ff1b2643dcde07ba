"""The gate's sampling tolerance: a rate on few objects may move by chance, a real degradation still fails."""

from __future__ import annotations

import json
import math

import pytest

from omnibench.gate.baseline import BASELINE_FORMAT_V1, Baseline
from omnibench.gate.check import check_run
from omnibench.gate.rules import GateRules
from omnibench.gate.sampling import SAMPLING_Z, sampling_tolerance
from tests.gate.test_gate import edited_copy

DR_ALL = "detection rate (frame) all all"


@pytest.fixture(scope="module")
def baseline_file(scene_run, tmp_path_factory):
    return Baseline.from_run(scene_run).save(tmp_path_factory.mktemp("sampling") / "baseline.json")


def _row(result, method, metric):
    rows = result.rows[(result.rows["method"] == method) & (result.rows["metric"] == metric)]
    assert len(rows) == 1, (method, metric)
    return rows.iloc[0]


@pytest.mark.parametrize(("rate", "units", "expected"), [
    (1.0, 3, SAMPLING_Z * math.sqrt(2 * 0.8 * 0.2 / 3)),      # plus-two estimate: (3 + 1) / 5 = 0.8
    (0.0, 3, SAMPLING_Z * math.sqrt(2 * 0.2 * 0.8 / 3)),
    (0.5, 98, SAMPLING_Z * math.sqrt(2 * 0.25 / 98)),          # (49 + 1) / 100 = 0.5
    (0.9, 0, 0.0),                                             # no count: nothing to scale by
    (math.nan, 10, 0.0),
])
def test_sampling_tolerance_known_answers(rate, units, expected):
    assert sampling_tolerance(rate, units) == pytest.approx(expected)


def test_sampling_tolerance_shrinks_with_the_count_below_the_one_point_floor():
    tolerances = [sampling_tolerance(0.9, n) for n in (3, 30, 300, 3000, 30000)]
    assert tolerances == sorted(tolerances, reverse=True)
    assert tolerances[0] > 0.5 and tolerances[-1] < 0.01  # the fixed tolerance holds for large counts


def _one_object_fewer(methods):
    """A hand edit standing for a rerun in which one of the scene's 3 objects is detected in a third fewer of its
    frames (the 0.917 -> 0.583 of a 3-object bin); the real reruns with another seed are in test_gate_seed_rerun.py."""
    cell = methods["proposed"]["detection_rate"]["all"]["all"]["frame"]
    cell["rate"] -= 1.0 / 3.0


def test_a_three_object_bin_that_moves_by_chance_passes(scene_run, baseline_file, tmp_path):
    ref = next(v for v in Baseline.load(baseline_file).values if v.method == "proposed" and v.metric == DR_ALL)
    assert ref.units == 3 and ref.value > 0.9
    rerun = edited_copy(scene_run, tmp_path, _one_object_fewer)
    result = check_run(rerun, baseline_file)
    assert result.passed, result.problems()
    row = _row(result, "proposed", DR_ALL)
    assert row["status"] == "ok" and row["units"] == 3
    assert row["delta"] == pytest.approx(-1 / 3) and row["allowed"] > 1 / 3
    # the fixed one-point tolerance alone (sampling: false) fails the same rerun
    rules = tmp_path / "fixed.yaml"
    rules.write_text("sampling: false\n")
    fixed = check_run(rerun, baseline_file, GateRules.load(rules))
    assert not fixed.passed
    assert _row(fixed, "proposed", DR_ALL)["status"] == "regressed"
    assert _row(fixed, "proposed", DR_ALL)["allowed"] == pytest.approx(0.01)


def test_the_degraded_parameter_run_still_fails(scene_run_variant, baseline_file):
    # morph_iterations: 3 erodes the small objects away: tracking and localisation fall far beyond their tolerance
    result = check_run(scene_run_variant, baseline_file)
    assert not result.passed
    regressed = result.rows[result.rows["status"] == "regressed"]
    assert {"tracking: clear.mota", "tracking: hota.hota"} <= set(regressed["metric"])
    assert ("proposed", "localisation: recall") in set(zip(regressed["method"], regressed["metric"], strict=True))
    # every rate's allowance is at least its fixed tolerance and at least its sampling tolerance
    rates = result.rows[result.rows["units"] > 0]
    assert not rates.empty
    for row in rates.itertuples(index=False):
        assert row.allowed >= sampling_tolerance(row.baseline, row.units) - 1e-12
        assert row.allowed >= 0.01 - 1e-12 or not row.metric.startswith("detection rate")


def test_baselines_keep_the_units_and_old_baselines_still_read(scene_run, baseline_file, tmp_path):
    saved = json.loads(baseline_file.read_text())
    assert saved["format"] == "omnibench-baseline/2"
    assert next(r for r in saved["values"] if r["method"] == "proposed" and r["metric"] == DR_ALL)["units"] == 3
    old = tmp_path / "old.json"
    saved["format"] = BASELINE_FORMAT_V1
    for row in saved["values"]:
        del row["units"]
    old.write_text(json.dumps(saved))
    loaded = Baseline.load(old)
    assert not loaded.has_units and {v.units for v in loaded.values} == {0}
    rerun = edited_copy(scene_run, tmp_path, _one_object_fewer)
    result = check_run(rerun, old)
    assert result.passed  # the run's own counts scale the tolerances
    assert any("keeps no unit counts" in n and "omnibench baseline" in n for n in result.notes)
    new = check_run(rerun, baseline_file)
    assert list(result.rows["allowed"].fillna(-1)) == list(new.rows["allowed"].fillna(-1))
    assert not any("unit counts" in n for n in new.notes)
