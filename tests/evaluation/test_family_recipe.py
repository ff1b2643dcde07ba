"""The metric-family recipe of ``docs/internals.md``: a family written in one module (here, in the test) and
registered shows in ``metrics.json``, the report, ``compare`` and the regression gate without any other change."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import pandas as pd
import pytest

from omnibench import registry
from omnibench.evaluation.family import JobInput, Metric, MetricFamily, ReportTable, ratio
from omnibench.evaluation.params import ScoringParams
from omnibench.evaluation.results import RunEvaluation
from omnibench.gate.baseline import Baseline
from omnibench.gate.check import check_run
from omnibench.reporting.compare import compare_runs
from tests.reporting.scene_runs import make_run

#: Every test reads two runs of a scene (about 17 s to make): slow.
pytestmark = pytest.mark.slow

NAME = "test_detections_per_frame"
METRIC = "detections_per_frame: per_frame"


@dataclass(frozen=True, slots=True)
class DetectionsPerFrame:
    """Detections on the scored frames and their mean per frame."""

    detections: int
    frames: int
    per_frame: float


class DetectionsPerFrameFamily(MetricFamily[DetectionsPerFrame]):
    """Detections per scored frame (a test-only family of the recipe in docs/internals.md, ``docs/metrics.md``).

    Parameters
    ----------
    warmup_frames : int
        Frames at the start of each clip that are not scored (shared with the settings).
    """

    section = "detections_per_frame"
    order = 90
    Params = ScoringParams
    Summary = DetectionsPerFrame
    metrics = (Metric(METRIC, "higher", abs=0.25, title="detections per frame", fmt=".2f"),)
    report = ReportTable("detections-per-frame", "Detections per frame", "Every detection of the scored frames.",
                         "detections-per-frame-table", "Detections per frame per method")

    def compute(self, job: JobInput) -> tuple[int, int]:
        return len(job.det_matches), job.frames[1] - job.frames[0]

    def combine(self, jobs: Sequence[Any]) -> DetectionsPerFrame:
        detections = sum(j.counts[self.section][0] for j in jobs)
        frames = sum(j.counts[self.section][1] for j in jobs)
        return DetectionsPerFrame(detections, frames, ratio(detections, frames))

    def table(self, methods: Sequence[Any]) -> pd.DataFrame:
        return pd.DataFrame([{"method": m.label, "detections per frame": DetectionsPerFrameFamily.of(m).per_frame}
                             for m in methods])


@pytest.fixture(scope="module")
def family_runs(tmp_path_factory):
    """Two finished runs of the scene clip with the test family registered (removed again afterwards)."""
    registry.metrics.register(NAME)(DetectionsPerFrameFamily)
    try:
        yield [make_run(tmp_path_factory.mktemp(f"family_run_{k}"), formats="[md]") for k in range(2)]
    finally:
        registry.metrics._components.pop(NAME, None)


def test_family_section_is_in_metrics_json_and_round_trips(family_runs):
    data = json.loads((family_runs[0] / "metrics.json").read_text())
    section = data["methods"]["mog2"]["detections_per_frame"]
    assert section["detections"] > 0 and section["per_frame"] == pytest.approx(section["detections"] / section["frames"])
    loaded = RunEvaluation.load(family_runs[0] / "metrics.json")
    assert DetectionsPerFrameFamily.of(loaded.methods["mog2"]) == DetectionsPerFrame(**section)
    assert set(loaded.to_frame()["section"]) >= {"detections_per_frame"}


def test_family_table_is_in_the_report(family_runs):
    text = (family_runs[0] / "summary.md").read_text()
    assert "Detections per frame per method" in text


def test_family_metric_is_compared(family_runs):
    comparison = compare_runs(family_runs)
    rows = comparison.metrics[comparison.metrics["metric"] == METRIC]
    # the pipeline's row equals its detector's (the same detections), so it is listed once, under the detector
    assert set(rows["method"]) == {"proposed", "mog2"}
    assert not comparison.changed()["metric"].eq(METRIC).any()  # the same run twice: unchanged


def test_family_metric_is_gated_with_its_direction_and_tolerance(family_runs, tmp_path):
    baseline = Baseline.from_run(family_runs[0])
    ours = [v for v in baseline.values if v.metric == METRIC]
    assert ours and {v.direction for v in ours} == {"higher"}
    path = baseline.save(tmp_path / "baseline.json")
    assert check_run(family_runs[1], path).passed
    data = json.loads(path.read_text())
    for row in data["values"]:
        if row["metric"] == METRIC and row["method"] == "mog2":
            row["value"] += 0.3  # beyond the family's tolerance of 0.25: the run is now worse than the baseline
    path.write_text(json.dumps(data))
    result = check_run(family_runs[1], path)
    regressed = result.rows[result.rows["status"] == "regressed"]
    assert not result.passed
    assert list(zip(regressed["method"], regressed["metric"], strict=True)) == [("mog2", METRIC)]
    assert regressed["allowed"].iloc[0] == pytest.approx(0.25)
