"""``omnibench check`` on a real rerun with another seed: the rates on few objects that moved pass, a degraded
parameter still fails (docs/gate.md, Rates on few units).

Three runs of the hand-made scene (:mod:`tests.reporting.scene_runs`) with visible sensor noise (uniform in 0-19
grey levels): run A with noise seed 1 (the baseline), run B with the same config and noise seed 4 (a rerun), and
the degraded run, seed 1 with ``morph_iterations: 3``. The scene has 3 objects: every class and distance bin holds
one of them and the ``all`` bins all three.

The gate checks the detector (``methods: [proposed]``) without its false-positive counts (``fp``,
``fp_per_frame``, ``fp_per_minute``): counts have no unit count behind them, so they keep their fixed 5 % and a
rerun with other noise moves them by more (asserted below, so the rules file hides nothing else).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from omnibench.cli import main
from omnibench.gate.baseline import Baseline
from omnibench.gate.check import check_run
from omnibench.gate.rules import GateRules
from omnibench.gate.sampling import sampling_tolerance
from tests.reporting.scene_runs import make_run

pytestmark = pytest.mark.slow  # three runs of the scene, about 25 s each on a busy machine

NOISE, SEED_A, SEED_B = 20, 1, 4
FIXED_TOLERANCE = 0.01
RULES = """\
methods: [proposed]
rules:
  - match: "false_positives: fp"
    skip: true
  - match: "false_positives: fp_per_*"
    skip: true
"""


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("seed_rerun")
    return {
        "a": make_run(root / "a", noise=NOISE, noise_seed=SEED_A),
        "b": make_run(root / "b", noise=NOISE, noise_seed=SEED_B),
        "degraded": make_run(root / "degraded", noise=NOISE, noise_seed=SEED_A, name="scene_variant",
                             proposed_params="{morph_iterations: 3}"),
    }


@pytest.fixture(scope="module")
def gate(runs, tmp_path_factory) -> tuple[Path, Path, Path]:
    folder = tmp_path_factory.mktemp("seed_rerun_gate")
    baseline = Baseline.from_run(runs["a"]).save(folder / "baseline.json")
    rules = folder / "rules.yaml"
    rules.write_text(RULES)
    fixed = folder / "fixed.yaml"
    fixed.write_text("sampling: false\n" + RULES)
    return baseline, rules, fixed


def _check(capsys, run: Path, baseline: Path, rules: Path) -> int:
    try:
        main(["check", str(run), "--baseline", str(baseline), "--rules", str(rules), "--out", str(baseline.parent / "g.md")])
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    capsys.readouterr()
    (baseline.parent / "g.md").unlink(missing_ok=True)
    (baseline.parent / "g.json").unlink(missing_ok=True)
    return code


def test_the_rerun_differs_from_the_baseline_run(runs):
    a = (runs["a"] / "metrics.json").read_text()
    assert a != (runs["b"] / "metrics.json").read_text()  # other noise, other numbers: a real rerun


def test_a_rerun_with_another_seed_passes_on_the_bins_of_few_objects_that_moved(runs, gate, capsys):
    baseline, rules, fixed = gate
    result = check_run(runs["b"], baseline, GateRules.load(rules))
    assert result.passed, result.problems()
    rows = result.rows
    few = rows[(rows["units"] > 0) & (rows["units"] <= 3)]
    moved = few[few["delta"].abs() > FIXED_TOLERANCE]  # beyond the fixed one point
    assert len(moved) >= 3, few[["metric", "delta"]]
    assert set(moved["status"]) == {"ok"}
    for row in moved.itertuples(index=False):
        assert row.allowed == pytest.approx(max(FIXED_TOLERANCE, sampling_tolerance(row.baseline, row.units)))
    assert set(rows[rows["units"] == 3]["status"]) == {"ok"}  # the bins of all three objects
    # the fixed tolerance alone fails the same rerun, on exactly those bins
    alone = check_run(runs["b"], baseline, GateRules.load(fixed))
    assert not alone.passed
    regressed = alone.rows[alone.rows["status"] == "regressed"]
    assert set(regressed["metric"]) <= set(moved["metric"]) and not regressed.empty
    # the command line agrees: exit 0, and 1 with the fixed tolerance
    assert _check(capsys, runs["b"], baseline, rules) == 0
    assert _check(capsys, runs["b"], baseline, fixed) == 1


def test_what_the_rules_leave_out_is_only_unscaled_counts_and_other_methods(runs, gate):
    baseline, _, _ = gate
    everything = check_run(runs["b"], baseline)
    regressed = everything.rows[everything.rows["status"] == "regressed"]
    assert (regressed["units"] == 0).all()  # no rate with a unit count behind it regresses
    proposed = regressed[regressed["method"] == "proposed"]
    assert set(proposed["metric"]) <= {"false_positives: fp", "false_positives: fp_per_frame",
                                       "false_positives: fp_per_minute"}


def test_the_degraded_parameter_run_still_fails(runs, gate, capsys):
    baseline, rules, _ = gate
    result = check_run(runs["degraded"], baseline, GateRules.load(rules))
    assert not result.passed
    regressed = result.rows[result.rows["status"] == "regressed"]
    assert {"localisation: recall", "false_positives: tp"} <= set(regressed["metric"])
    assert _check(capsys, runs["degraded"], baseline, rules) == 1
