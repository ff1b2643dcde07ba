"""End-to-end runs: outputs, cache reuse, worker-count and executor parity, failures."""

from __future__ import annotations

import json

import pandas as pd

import omnibench
from tests.runner.conftest import metrics_of, tiny_config


def test_run_writes_a_complete_run_directory_and_reuses_jobs(tmp_path, isolated_cache):
    cfg = tiny_config(tmp_path)
    first = omnibench.run(cfg, workers=1)
    assert first.status == "finished" and first.computed > 0
    run_dir = first.run_dir
    manifest = json.loads((run_dir / "manifest.json").read_text())
    assert manifest["status"] == "finished" and manifest["config_hash"]
    assert (run_dir / "metrics.json").is_file()
    results = omnibench.open_run(run_dir)
    dets = results.table("sunny-s3", "proposed")
    assert {"frame", "x", "y", "w", "h", "cx", "cy"} <= set(dets.columns) and len(dets) > 0
    tracks = results.table("sunny-s3", "proposed", "tracks", tracker="paper_kalman")
    assert len(tracks) > 0
    for parquet in run_dir.rglob("*.parquet"):
        pd.read_parquet(parquet)
    second = omnibench.run(cfg, workers=1)
    assert second.computed == 0 and second.reused == first.computed - 1  # the clip is cached, not a job of this run
    assert metrics_of(second.run_dir) == metrics_of(run_dir)


def test_same_metrics_with_one_and_two_workers(tmp_path, isolated_cache):
    cfg = tiny_config(tmp_path)
    one = omnibench.run(cfg, workers=1)
    two = omnibench.run(cfg, workers=2, force=True)
    assert two.computed > 0
    assert metrics_of(one.run_dir) == metrics_of(two.run_dir)


def test_unreadable_clip_and_failing_detector_are_reported_while_other_jobs_finish(tmp_path, isolated_cache):
    from omnibench import registry
    from tests.runner.failing_detector import FailingDetector

    registry.detectors.names()
    registry.detectors.add("failing_test_detector", FailingDetector, origin="tests")
    bad = tmp_path / "broken.mp4"
    bad.write_bytes(b"not a video at all")
    cfg = tiny_config(tmp_path)
    text = cfg.read_text().replace("clips:\n", f"clips:\n  - path: {bad}\n", 1)
    text = text.replace("detectors:\n", "detectors:\n  - name: failing_test_detector\n", 1)
    cfg.write_text(text)
    outcome = omnibench.run(cfg, workers=1)
    assert outcome.status == "failed" and outcome.exit_code == 1
    what = {(f.clip, f.component) for f in outcome.failures}
    assert ("broken", "clip reader") in what
    assert ("sunny-s3", "detector failing_test_detector") in what
    assert (outcome.run_dir / "metrics.json").is_file()  # the other jobs finished and were combined
