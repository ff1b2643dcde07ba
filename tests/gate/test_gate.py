"""Regression gate (omnibench baseline / check): known-answer regressions, tolerances, rules and bad input."""

from __future__ import annotations

import json
import shutil
from fnmatch import fnmatchcase
from pathlib import Path
from types import SimpleNamespace

import pytest
from typer.testing import CliRunner

from omnibench.cli import app, main
from omnibench.errors import OmnibenchError
from omnibench.evaluation.family import family_classes
from omnibench.gate.baseline import Baseline
from omnibench.gate.check import check_run
from omnibench.gate.rules import GateRules
from omnibench.gate.sampling import sampling_tolerance

DR_ALL = "detection rate (frame) all all"


@pytest.fixture(scope="module")
def baseline_file(scene_run, tmp_path_factory) -> Path:
    return Baseline.from_run(scene_run).save(tmp_path_factory.mktemp("gate") / "baseline.json")


def edited_copy(run: Path, folder: Path, edit) -> Path:
    """A copy of a finished run whose metrics.json was changed by ``edit(methods)``."""
    copy = folder / "edited_run"
    shutil.copytree(run, copy)
    path = copy / "metrics.json"
    data = json.loads(path.read_text())
    edit(data["methods"])
    path.write_text(json.dumps(data))
    return copy


def _degrade(methods):
    # every object missed: worse by more than the sampling tolerance of its 3 objects (docs/gate.md): regressed
    methods["proposed"]["detection_rate"]["all"]["all"]["frame"]["rate"] = 0.0
    methods["proposed"]["false_positives"]["fp_rate"] += 0.005                   # worse by 0.5 points: tolerated
    methods["mog2"]["localisation"]["recall"] += 0.2                              # better: improved
    del methods["proposed+paper_kalman"]                                          # gone: every metric missing


@pytest.fixture(scope="module")
def degraded_run(scene_run, tmp_path_factory) -> Path:
    return edited_copy(scene_run, tmp_path_factory.mktemp("degraded"), _degrade)


def _status(result, method, metric):
    row = result.rows[(result.rows["method"] == method) & (result.rows["metric"] == metric)]
    assert len(row) == 1, (method, metric)
    return row.iloc[0]


def test_a_run_passes_against_its_own_baseline(scene_run, baseline_file, tmp_path):
    baseline = Baseline.load(baseline_file)
    assert {v.method for v in baseline.values} == {"proposed", "mog2", "proposed+paper_kalman"}
    assert baseline.clips == ["scene"]
    result = check_run(scene_run, baseline_file)
    assert result.passed
    assert len(result.rows) == len(baseline.values) and set(result.rows["status"]) == {"ok"}
    assert (result.rows["delta"].dropna() == 0).all()
    out = tmp_path / "g" / "gate.md"
    cli = CliRunner().invoke(app, ["check", str(scene_run), "--baseline", str(baseline_file), "--out", str(out)])
    assert cli.exit_code == 0, cli.output
    assert "gate passed" in cli.output and "0 regressed" in cli.output
    assert json.loads(out.with_suffix(".json").read_text())["passed"] is True
    assert "gate passed" in out.read_text()


def test_known_regression_fails_while_tolerated_and_improved_changes_pass(degraded_run, baseline_file):
    result = check_run(degraded_run, baseline_file)
    assert not result.passed
    regressed = result.rows[result.rows["status"] == "regressed"]
    assert list(zip(regressed["method"], regressed["metric"], strict=True)) == [("proposed", DR_ALL)]
    row = _status(result, "proposed", DR_ALL)
    assert row["delta"] == pytest.approx(-row["baseline"]) and row["units"] == 3
    assert row["allowed"] == pytest.approx(sampling_tolerance(row["baseline"], 3)) and row["allowed"] > 0.01
    assert _status(result, "proposed", "false_positives: fp_rate")["status"] == "ok"
    assert _status(result, "mog2", "localisation: recall")["status"] == "improved"
    tracked = [v for v in Baseline.load(baseline_file).values if v.method == "proposed+paper_kalman"]
    assert result.count("missing") == len(tracked) > 0


def test_check_command_exits_1_and_names_the_regression(degraded_run, baseline_file, tmp_path):
    cli = CliRunner().invoke(app, ["check", str(degraded_run), "--baseline", str(baseline_file)])
    assert cli.exit_code == 1
    assert f"regressed: proposed: {DR_ALL}:" in cli.output and "gate FAILED" in cli.output
    assert "missing: proposed+paper_kalman:" in cli.output
    saved = json.loads((degraded_run / "gate.json").read_text())
    assert saved["passed"] is False and len(saved["rows"]) > 0


def test_rules_change_tolerances_skip_metrics_and_select_methods(degraded_run, baseline_file, tmp_path):
    rules = tmp_path / "rules.yaml"
    rules.write_text(f'methods: [proposed, mog2]\nrules:\n  - match: "{DR_ALL}"\n    abs: 1.0\n'
                     '  - match: "pixel: *"\n    skip: true\n')
    result = check_run(degraded_run, baseline_file, GateRules.load(rules))
    assert result.passed  # within the rule's 100 points; the tracker's missing metrics are not gated
    assert not result.rows["metric"].str.startswith("pixel: ").any()
    assert result.skipped > 0
    assert set(result.rows["method"]) == {"proposed", "mog2"}


def test_use_ci_forgives_a_regression_inside_the_baseline_interval(degraded_run, baseline_file, tmp_path):
    ref = next(v for v in Baseline.load(baseline_file).values if v.method == "proposed" and v.metric == DR_ALL)
    rules = tmp_path / "ci.yaml"
    rules.write_text("use_ci: true\nmethods: [proposed]\n")
    result = check_run(degraded_run, baseline_file, GateRules.load(rules))
    inside = ref.ci_lo <= 0.0 <= ref.ci_hi
    assert _status(result, "proposed", DR_ALL)["status"] == ("ok" if inside else "regressed")


def test_real_parameter_change_is_judged_metric_by_metric(scene_run_variant, baseline_file):
    result = check_run(scene_run_variant, baseline_file)
    assert any("config differs" in n for n in result.notes)
    rows = result.rows
    assert set(rows.loc[rows["method"] == "mog2", "status"]) == {"ok"}  # mog2 did not change
    worse = rows["delta"].where(rows["direction"] == "lower", -rows["delta"])
    finite = rows["baseline"].notna() & rows["value"].notna()
    assert ((rows["status"] == "regressed") == (finite & (worse > rows["allowed"]))).all()
    assert ((rows["status"] == "improved") == (finite & (worse < -rows["allowed"]))).all()


@pytest.mark.parametrize(("metric", "unit", "expected"), [
    (DR_ALL, None, "higher"), ("detection rate (object) pedestrian 5-10", None, "higher"),
    ("false_positives: fp_rate", None, "lower"), ("false_positives: tp", None, "higher"),
    ("tracking: clear.idsw", None, "lower"), ("tracking: hota.hota", None, "higher"),
    ("tracking: clear.motp", "px", "lower"), ("tracking: clear.motp", "iou", "higher"),
    ("pixel: f_measure", None, "higher"), ("pixel: pwc", None, "lower"),
])
def test_metric_directions(metric, unit, expected):
    owners = [cls for cls in family_classes() if cls.spec_for(metric) is not None]
    assert len(owners) == 1, metric  # every gated metric is declared by exactly one family
    summary = SimpleNamespace(clear={"motp_unit": unit})
    assert owners[0]().direction(metric, summary) == expected


def test_baseline_round_trip_keeps_values_and_nans(baseline_file, tmp_path):
    first = Baseline.load(baseline_file)
    again = Baseline.load(first.save(tmp_path / "again.json"))
    assert len(again.values) == len(first.values)
    for a, b in zip(first.values, again.values, strict=True):
        assert (a.method, a.metric, a.direction) == (b.method, b.metric, b.direction)
        for x, y in ((a.value, b.value), (a.ci_lo, b.ci_lo), (a.ci_hi, b.ci_hi)):
            assert x == y or (x != x and y != y)


def test_baseline_command(scene_run, tmp_path):
    out = tmp_path / "b.json"
    cli = CliRunner().invoke(app, ["baseline", str(scene_run), "--out", str(out)])
    assert cli.exit_code == 0, cli.output
    assert "metrics of 3 methods" in cli.output and Baseline.load(out).clips == ["scene"]


@pytest.mark.parametrize(("content", "message"), [
    (None, "baseline file not found"),
    ("{not json", "malformed JSON"),
    ('{"values": []}', "not an omnibench baseline"),
    ('{"format": "omnibench-baseline/1", "values": []}', "malformed baseline"),
])
def test_bad_baseline_file_is_one_line_error(scene_run, tmp_path, capsys, content, message):
    path = tmp_path / "b.json"
    if content is not None:
        path.write_text(content)
    with pytest.raises(OmnibenchError, match=message):
        check_run(scene_run, path)
    with pytest.raises(SystemExit) as exit_:
        main(["check", str(scene_run), "--baseline", str(path)])
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {path}") and "\n" not in err  # JSON syntax errors add the line: path:1
    assert not (scene_run / "gate.md").exists()  # nothing written


def test_baseline_of_other_clips_is_refused(scene_run, baseline_file, tmp_path):
    data = json.loads(Path(baseline_file).read_text())
    data["clips"] = ["another-clip"]
    other = tmp_path / "other.json"
    other.write_text(json.dumps(data))
    with pytest.raises(OmnibenchError, match="not comparable"):
        check_run(scene_run, other)


@pytest.mark.parametrize(("rules", "message"), [
    ("rules:\n  - match: x\n    tolerance: 1\n", r"rules\[0\]\.tolerance: unknown key"),
    ("rules:\n  - match: x\n    abs: -1\n", r"rules\[0\]\.abs: .*greater than or equal to 0"),
    ("use_ci: [1, 2\n", "YAML syntax error"),
    ("- a\n- b\n", "must be a mapping"),
])
def test_bad_rules_file_is_one_line_error(tmp_path, rules, message):
    path = tmp_path / "rules.yaml"
    path.write_text(rules)
    with pytest.raises(OmnibenchError, match=message) as err:
        GateRules.load(path)
    assert str(path) in err.value.one_line()


def test_rules_that_gate_nothing_are_errors_and_unused_rules_are_noted(scene_run, baseline_file, tmp_path):
    typo = tmp_path / "typo.yaml"
    typo.write_text("methods: [propsed]\n")
    with pytest.raises(OmnibenchError, match=r"rules: methods: 'propsed' not in the baseline \(it has mog2, proposed"):
        check_run(scene_run, baseline_file, GateRules.load(typo))
    everything = tmp_path / "all.yaml"
    everything.write_text('rules:\n  - match: "*"\n    skip: true\n')
    with pytest.raises(OmnibenchError, match="the rules leave no metric to gate"):
        check_run(scene_run, baseline_file, GateRules.load(everything))
    unused = tmp_path / "unused.yaml"
    unused.write_text('rules:\n  - match: "detection rate (frame) bicycle *"\n    abs: 0.5\n')
    result = check_run(scene_run, baseline_file, GateRules.load(unused))
    assert result.passed and any("rule 0 (match 'detection rate (frame) bicycle *'" in n for n in result.notes)


def _withhold(methods):
    methods["proposed"]["false_positives"] = None          # as on clips whose annotation is not exhaustive
    tracking = methods["proposed+paper_kalman"]["tracking"]  # as on clips without ground-truth identities
    tracking.update(clear={}, hota={}, matching_error_rate=None)


def test_withheld_metrics_are_not_testable_not_missing(scene_run, baseline_file, tmp_path):
    from omnibench.evaluation.notes import IDENTITY_METRICS, NOT_EXHAUSTIVE

    withheld = edited_copy(scene_run, tmp_path, _withhold)
    result = check_run(withheld, baseline_file)
    assert result.passed, result.problems()
    row = _status(result, "proposed", "false_positives: fp_rate")
    assert (row["status"], row["reason"]) == ("not_testable", NOT_EXHAUSTIVE)
    row = _status(result, "proposed+paper_kalman", "tracking: clear.mota")
    assert (row["status"], row["reason"]) == ("not_testable", IDENTITY_METRICS)
    # |p_pred - p_det| and the position errors need no identities: still judged
    assert _status(result, "proposed+paper_kalman", "tracking: innovation_px")["status"] == "ok"
    # a detector alone has no tracking metrics to withhold; what was computed is still judged
    assert not result.rows["metric"][result.rows["method"] == "proposed"].str.startswith("tracking").any()
    assert _status(result, "proposed", DR_ALL)["status"] == "ok"
    from omnibench.evaluation.families.false_positives import FalsePositives
    from omnibench.evaluation.families.tracking import IDENTITY_PATTERNS, Tracking

    withheld_fp = len(FalsePositives.metrics)  # every declared FP metric of each detector-only method (one here)
    withheld_ids = sum(any(fnmatchcase(m.name, p) for p in IDENTITY_PATTERNS) for m in Tracking.metrics)
    assert withheld_ids == 8  # matching error rate, MOTA, MOTP, IDF1, IDSW, HOTA, DetA, AssA
    assert result.count("not_testable") == withheld_fp + withheld_ids and "not_testable" in result.headline()
    assert f"Not testable on these clips ({withheld_fp + withheld_ids})" in result.to_markdown()
    # a baseline that withheld them: the run that computes them again has new values, not regressions
    stored = Baseline.from_run(withheld).save(tmp_path / "withheld.json")
    assert _status(check_run(scene_run, stored), "proposed", "false_positives: fp_rate")["status"] == "new"
    assert check_run(scene_run, stored).passed
