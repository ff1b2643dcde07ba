"""End-to-end runs: outputs, cache reuse, worker-count and executor parity, failures."""

from __future__ import annotations

import json

import pandas as pd
import pytest

import omnibench
from omnibench.runner.run import execute
from tests.runner.conftest import metrics_of, tiny_config


def test_run_writes_a_complete_run_directory_and_reuses_jobs(tmp_path, shared_cache):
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
    assert second.computed == 0 and second.reused == 4  # 2 detect + 2 evaluation jobs, all from the cache
    assert metrics_of(second.run_dir) == metrics_of(run_dir)


@pytest.mark.slow
def test_same_metrics_with_one_and_two_workers_and_dask(tmp_path, shared_cache):
    cfg = tiny_config(tmp_path)
    one = omnibench.run(cfg, workers=1)
    two = omnibench.run(cfg, workers=2, force=True)
    dask = omnibench.run(cfg, workers=2, executor="dask", force=True)
    assert two.computed == 4 and dask.computed == 4
    assert json.loads((dask.run_dir / "manifest.json").read_text())["extra"]["executor"] == "dask"
    assert metrics_of(one.run_dir) == metrics_of(two.run_dir) == metrics_of(dask.run_dir)


@pytest.mark.slow
def test_quick_config_identical_across_workers_and_executors(tmp_path, shared_cache):
    from pathlib import Path

    quick = Path(__file__).resolve().parents[2] / "configs" / "quick.yaml"
    runs = {"runs_dir": str(tmp_path / "runs")}
    a = omnibench.run(quick, workers=1, output=runs)
    b = omnibench.run(quick, workers=2, force=True, output=runs)
    c = omnibench.run(quick, workers=2, executor="dask", force=True, output=runs)
    assert a.status == b.status == c.status == "finished"
    assert metrics_of(a.run_dir) == metrics_of(b.run_dir) == metrics_of(c.run_dir)


def test_unreadable_clip_and_failing_detector_are_reported_while_other_jobs_finish(tmp_path, shared_cache, request):
    from omnibench import registry
    from tests.runner.failing_detector import FailingDetector

    registry.detectors.names()
    registry.detectors.add("failing_test_detector", FailingDetector, origin="tests")
    request.addfinalizer(lambda: registry.detectors._components.pop("failing_test_detector", None))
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


def test_chunked_run_matches_the_unsplit_run(tmp_path, shared_cache):
    """Warm-up rule (``ExecutorSettings.chunk_warmup_frames``): each chunk first replays the frames before it.

    A detector whose memory is shorter than the warm-up (frame differencing) gives exactly the unsplit
    detections. A GMM keeps learning for ~2 x history frames, so a chunked GMM run matches only within a
    tolerance; stated tolerance for this 6 s clip with a 20-frame warm-up: overall detection rate within
    0.05 (absolute). Tracking ids restart in every chunk (offset by 1e6 per chunk), so tracking metrics
    are not covered by the tolerance.
    """
    from omnibench.config import load_config

    cfg = tiny_config(tmp_path, second_detector="frame_difference")
    whole = omnibench.run(cfg, workers=1)
    loaded = load_config(cfg, {"executor": {"kind": "local", "chunk_frames": 20, "chunk_warmup_frames": 20}})
    chunked = execute(loaded, workers=2, quiet=True)
    assert chunked.status == "finished"
    jobs = json.loads((chunked.run_dir / "jobs.json").read_text())
    assert max(j["chunk"] for j in jobs["detect"]) == 2  # 60 frames in three chunks
    a, b = omnibench.open_run(whole.run_dir), omnibench.open_run(chunked.run_dir)
    cols = ["frame", "x", "y", "w", "h"]
    pd.testing.assert_frame_equal(a.table("sunny-s3", "frame_difference")[cols], b.table("sunny-s3", "frame_difference")[cols])
    ra = whole.metrics.methods["proposed"].detection_rate["all"]["all"].frame
    rb = chunked.metrics.methods["proposed"].detection_rate["all"]["all"].frame
    assert ra.total == rb.total and abs(ra.rate - rb.rate) <= 0.05
    tracks = b.table("sunny-s3", "proposed", "tracks", tracker="paper_kalman")
    assert tracks["frame"].is_monotonic_increasing and tracks["frame"].max() == 59


def test_run_dir_option_refuses_a_directory_that_holds_a_run(tmp_path, scene_run, capsys):
    from omnibench.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["run", str(tiny_config(tmp_path)), "--run-dir", str(scene_run)])
    assert exit_.value.code == 2
    assert capsys.readouterr().err.strip() == (f"error: {scene_run}: already holds a run (finish it with --resume, "
                                               "or choose another --run-dir)")
