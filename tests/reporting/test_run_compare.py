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
    # the scene's 3 objects are too few for a paired interval of the difference, and no interval flags nothing
    assert cell["units"] == 3 < MIN_UNITS
    assert np.isnan(row[f"paired low {other}"]) and not row[f"significant {other}"]
    html = write_comparison(comparison, tmp_path / "compare.html").read_text()
    assert 'id="config-table"' in html and 'id="other-changes-table"' in html
    assert "<img" in html and "<script" not in html
    md = write_comparison(comparison, tmp_path / "compare.md", "md").read_text()
    assert f"{len(changed)} of {len(comparison.metrics)} metrics differ" in md
    assert "detectors[0].params.morph_iterations" in md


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
    assert "metrics changed" in result.output and "detectors[0].params.morph_iterations: (not set) -> 3" in result.output
    same = CliRunner().invoke(app, ["compare", str(scene_run), str(scene_run), "--out", str(tmp_path / "s.html")])
    assert same.exit_code == 0 and ": 0 of " in same.output


def test_compare_needs_two_runs(scene_run):
    with pytest.raises(OmnibenchError, match="at least two"):
        compare_runs([scene_run])
