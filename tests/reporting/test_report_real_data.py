"""The report of a run on a real clip (MOT360 demo: 360-degree video, one annotated person, not exhaustive)."""

from __future__ import annotations

import os
import textwrap
from pathlib import Path

import pytest

from omnibench.reporting.report import build_report

REPO = Path(__file__).resolve().parents[2]

pytestmark = [pytest.mark.slow, pytest.mark.data]


def test_report_of_a_non_exhaustive_real_clip_explains_the_missing_fp_rate(data_root, tmp_path, monkeypatch):
    from omnibench.api import run

    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("OMNIBENCH_DATA", str(data_root))
    config = tmp_path / "mot360.yaml"
    config.write_text(textwrap.dedent(f"""
        name: mot360
        clips:
          - manifest: {REPO / 'annotations' / 'mot360_demo.yaml'}
            frames: 60
        detectors:
          - name: proposed
            params: {{processing_width: 640}}
        trackers:
          - name: paper_kalman
        evaluation:
          bootstrap: 20
          warmup_frames: 20
        report:
          formats: [html, md]
        output:
          runs_dir: {tmp_path / 'runs'}
        """))
    outcome = run(config, workers=1, executor="local")
    assert outcome.status == "finished", outcome.failures
    run_dir = Path(outcome.run_dir)
    assert (run_dir / "report.html").is_file()  # written by the runner itself
    os.remove(run_dir / "report.html")
    build_report(run_dir)
    html = (run_dir / "report.html").read_text(encoding="utf-8")
    assert 'id="fp-table"' not in html
    assert "no clip of this run is exhaustively annotated" in html
    assert "not computed (no exhaustively annotated clip)" in html
    assert 'id="tracking-table"' in html and 'id="fig-overlay_strip"' in html
    assert "mot360_demo" in (run_dir / "summary.md").read_text(encoding="utf-8")
    # a partial annotation: MOT metrics on the annotated person only, and the report says so
    tracking = outcome.metrics.methods["proposed+paper_kalman"].tracking
    assert tracking.tracking_scope == "annotated_only" and tracking.dropped_predictions > 0
    assert 'id="mot-table"' in html and "annotated objects only" in html and "tracking_scope: annotated_only" in html
