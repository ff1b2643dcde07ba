"""A real sweep run: the runner's sweep table, its report section, its regeneration, compare, bad input (``docs/sweeps.md``)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from omnibench.cli import main
from omnibench.evaluation.results import RunEvaluation
from omnibench.reporting.compare import compare_runs, write_comparison
from omnibench.reporting.report import build_report
from omnibench.sweeps.pareto import FRONTS, pareto_mask
from omnibench.sweeps.results import SWEEP_CSV, SWEEP_TABLE, sweep_results
from omnibench.sweeps.table import ID_COLUMNS, METRIC_COLUMNS, NO_RESULT, OK, sweep_table
from tests.sweeps.sweep_runs import POINTS, points


def test_the_runner_writes_one_row_per_point(sweep_run):
    table = pd.read_parquet(sweep_run / SWEEP_TABLE)
    assert table["label"].tolist() == [p[0] for p in POINTS]
    assert table.columns.tolist() == [*ID_COLUMNS, "param.min_contour_length", "param.frame_threshold",
                                      *METRIC_COLUMNS, "front_fp", "front_ms"]
    assert table["param.min_contour_length"].tolist()[:4] == [7, 30, 60, 120]
    assert table["param.frame_threshold"].tolist()[4:] == [10, 60]
    assert table["param.frame_threshold"].isna().tolist() == [True] * 4 + [False] * 2
    assert set(table["status"]) == {OK}
    csv = pd.read_csv(sweep_run / SWEEP_CSV)
    assert csv["label"].tolist() == table["label"].tolist()
    np.testing.assert_allclose(csv["dr"], table["dr"])


def test_the_table_holds_the_stored_metrics(sweep_run):
    ev = RunEvaluation.load(sweep_run / "metrics.json")
    table = sweep_results(sweep_run).set_index("label")
    for label, m in ev.methods.items():
        cell = m.detection_rate["all"]["all"].frame
        row = table.loc[label]
        assert row["dr"] == cell.rate and row["dr_instances"] == cell.total
        assert row["fp_rate"] == m.false_positives.fp_rate and row["fp"] == m.false_positives.fp
        assert row["ms_per_frame"] == m.timing.stages["total"].mean_ms
        near = [c for b, c in m.detection_rate["all"].items() if b not in ("all", "unknown") and "-" in b
                and float(b.split("-")[1]) <= 25]
        assert row["dr_near_instances"] == sum(c.frame.total for c in near)


def test_front_columns_hold_exactly_the_undominated_points_of_each_method(sweep_run):
    table = sweep_results(sweep_run)
    for name, cost, rate in FRONTS:
        for _, part in table.groupby("method"):
            on = part[f"front_{name}"].to_numpy(bool)
            assert on.tolist() == pareto_mask(part[cost].to_numpy(float), part[rate].to_numpy(float)).tolist()
            assert on.any()
            for _, off in part[~on].iterrows():  # every point off the front is beaten by one on it
                beats = (part[cost] <= off[cost]) & (part[rate] >= off[rate]) & on
                assert beats.any()


def test_a_point_without_result_keeps_its_row(sweep_run):
    from omnibench.sweeps.points import SweepPoint

    ev = RunEvaluation.load(sweep_run / "metrics.json")
    table = sweep_table(ev, [*points(), SweepPoint("gone", "proposed", "proposed", "detector",
                                                   {"min_contour_length": 999})])
    row = table.iloc[-1]
    assert row["status"] == NO_RESULT and np.isnan(row["dr"]) and row["param.min_contour_length"] == 999


def test_the_report_has_the_operating_curves_section(sweep_run):
    md = (sweep_run / "summary.md").read_text(encoding="utf-8")
    html = (sweep_run / "report.html").read_text(encoding="utf-8")
    assert "## Operating curves" in md and 'id="operating-curves"' in html
    assert 'id="oc-levels-table"' in html and 'id="oc-points-table"' in html
    for level in ("Con 1 11.3 %", "Con 2 10.3 %", "Con 3 6.2 %", "Proposed 5.8 %"):
        assert f"DR at {level} FP" in md
    for stem in ("operating_curve_fp", "operating_curve_ms", "sensitivity_min_contour_length",
                 "sensitivity_frame_threshold"):
        assert (sweep_run / "figures" / f"{stem}.png").stat().st_size > 0
        assert f"figures/{stem}.png" in md


def test_report_regenerates_missing_sweep_results_identically(sweep_run, tmp_path):
    copy = Path(shutil.copytree(sweep_run, tmp_path / "run"))
    before = pd.read_parquet(copy / SWEEP_TABLE)
    (copy / SWEEP_TABLE).unlink()
    (copy / SWEEP_CSV).unlink()
    build_report(copy, ["md"])
    pd.testing.assert_frame_equal(pd.read_parquet(copy / SWEEP_TABLE), before)
    assert (copy / SWEEP_CSV).read_text() == (sweep_run / SWEEP_CSV).read_text()


def test_a_run_without_points_has_no_sweep_files_and_no_section(scene_run):
    build_report(scene_run, ["md"])
    assert not (scene_run / SWEEP_TABLE).exists() and not (scene_run / SWEEP_CSV).exists()
    assert sweep_results(scene_run) is None
    assert "Operating curves" not in (scene_run / "summary.md").read_text(encoding="utf-8")


def test_compare_shows_the_fronts_of_two_sweep_runs(sweep_run, scene_run, tmp_path):
    both = compare_runs([sweep_run, sweep_run])
    assert "compare_operating_curve_fp" in [f.name for f in both.figures]
    assert both.fronts["method"].tolist() == ["proposed", "con1", "proposed", "con1"]
    assert both.fronts["run"].str[:2].tolist() == ["A:", "A:", "B:", "B:"]
    md = write_comparison(both, tmp_path / "compare.md", "md").read_text(encoding="utf-8")
    assert "Detection rate at [P] Table 1's FP rates, each run's fronts" in md
    mixed = compare_runs([scene_run, sweep_run])
    assert mixed.fronts.empty and "compare_operating_curve_fp" not in [f.name for f in mixed.figures]


@pytest.mark.parametrize(("content", "what"), [
    ('{"points": [{"label": "x"}]}', "points[0]: a sweep point needs the keys"),
    ('[1, 2]', "expected a mapping with a 'points' list"),
])
def test_bad_sweep_points_give_one_error_line(sweep_run, tmp_path, capsys, content, what):
    copy = Path(shutil.copytree(sweep_run, tmp_path / "run"))
    (copy / "sweep_points.json").write_text(content)
    json.loads(content)  # the file itself is valid JSON: the error is about its content
    with pytest.raises(SystemExit) as exit_info:
        main(["report", str(copy), "--format", "md"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "sweep_points.json" in lines[0] and what in lines[0]


def test_a_tracker_point_gives_a_row_per_detector_it_follows(scene_run):
    from omnibench.sweeps.points import SweepPoint

    ev = RunEvaluation.load(scene_run / "metrics.json")
    point = SweepPoint("paper_kalman", "paper_kalman", "paper_kalman", "tracker", {"n_init": 3})
    table = sweep_table(ev, [point])
    m = ev.methods["proposed+paper_kalman"]
    assert table["label"].tolist() == ["proposed+paper_kalman"] and table["kind"].tolist() == ["tracker"]
    row = table.iloc[0]
    assert row["mota"] == m.tracking.clear["mota"] and row["hota"] == m.tracking.hota["hota"]
    assert row["dr"] == m.detection_rate["all"]["all"].frame.rate  # a tracker repeats its detector's detections
    assert row["fp_rate"] == m.false_positives.fp_rate
    assert sweep_table(ev, points()[:1])["status"].tolist() == [NO_RESULT]  # no such label in this run
