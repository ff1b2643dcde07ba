"""The console table of ``omnibench run`` (runner/summary.py): one ms/frame figure, the ``total`` stage."""

from __future__ import annotations

import json

from omnibench.evaluation.results import RunEvaluation
from omnibench.runner.summary import headline_rows

MS_COLUMN = 5


def test_console_ms_per_frame_is_the_total_stage_median_of_metrics_json_for_every_method(scene_run):
    path = scene_run / "metrics.json"
    raw = json.loads(path.read_text())["methods"]
    rows = headline_rows(RunEvaluation.load(path))
    assert sorted(row[0] for row in rows) == sorted(raw) and len(rows) >= 3  # detectors and a tracker
    for row in rows:
        stages = raw[row[0]]["timing"]["stages"]
        assert row[MS_COLUMN] == f"{stages['total']['median_ms']:.1f}"
        assert len(stages) > 2  # not the sum of the stage medians, which counts every stage twice
        assert float(row[MS_COLUMN]) < sum(s["median_ms"] for s in stages.values())


def test_a_method_without_timing_shows_a_dash(scene_run):
    metrics = RunEvaluation.load(scene_run / "metrics.json")
    label, method = next(iter(metrics.methods.items()))
    method.timing.stages.clear()
    row = next(r for r in headline_rows(metrics) if r[0] == label)
    assert row[MS_COLUMN] == "-"
