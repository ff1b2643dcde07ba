"""omnibench compare: a changed proposed parameter shows up with deltas; a run against itself shows nothing."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from omnibench.cli import app
from omnibench.errors import OmnibenchError
from omnibench.evaluation.intervals import MIN_UNITS
from omnibench.reporting.compare import compare_runs, write_comparison


def test_changed_proposed_parameter_lists_changed_metrics_with_deltas(scene_run, scene_run_variant, tmp_path):
    comparison = compare_runs([scene_run, scene_run_variant])
    base, other = comparison.runs
    changed = comparison.changed()
    assert not changed.empty
    assert set(changed["method"]) <= {"proposed", "proposed+paper_kalman"}  # mog2 did not change
    a = json.loads((scene_run / "metrics.json").read_text())["methods"]
    b = json.loads((scene_run_variant / "metrics.json").read_text())["methods"]
    row = comparison.metrics[(comparison.metrics["method"] == "proposed")
                             & (comparison.metrics["metric"] == "detection rate (frame) all all")].iloc[0]
    expected = b["proposed"]["detection_rate"]["all"]["all"]["frame"]["rate"] - \
        a["proposed"]["detection_rate"]["all"]["all"]["frame"]["rate"]
    assert row[f"delta {other}"] == pytest.approx(expected)
    cell = a["proposed"]["detection_rate"]["all"]["all"]["frame"]
    low, high = cell["low"], cell["high"]
    value = b["proposed"]["detection_rate"]["all"]["all"]["frame"]["rate"]
    # too few objects give no interval (null), and nothing lies outside a missing interval
    assert (low is None) == (cell["units"] < MIN_UNITS)
    assert bool(row[f"outside CI {other}"]) == (low is not None and not low <= value <= high)
    html = write_comparison(comparison, tmp_path / "compare.html").read_text()
    assert 'id="changed-table"' in html and "<img" in html and "<script" not in html
    md = write_comparison(comparison, tmp_path / "compare.md", "md").read_text()
    assert f"{len(changed)} metric(s) differ" in md


def test_run_compared_with_itself_shows_no_change(scene_run):
    comparison = compare_runs([scene_run, scene_run])
    assert comparison.changed().empty and comparison.flagged().empty
    delta = comparison.metrics[f"delta {comparison.runs[1]}"].to_numpy(float)
    assert np.all((delta == 0) | np.isnan(delta))


def test_compare_command(scene_run, scene_run_variant, tmp_path):
    out = tmp_path / "c.md"
    result = CliRunner().invoke(app, ["compare", str(scene_run), str(scene_run_variant), "--out", str(out),
                                      "--format", "md"])
    assert result.exit_code == 0, result.output
    assert "metrics changed" in result.output and "proposed: detection rate" in result.output
    same = CliRunner().invoke(app, ["compare", str(scene_run), str(scene_run), "--out", str(tmp_path / "s.html")])
    assert same.exit_code == 0 and ": 0 of " in same.output


def test_compare_needs_two_runs(scene_run):
    with pytest.raises(OmnibenchError, match="at least two"):
        compare_runs([scene_run])
