"""One pass over a clip feeds every detector: the same tables as each detector alone, per-job failures.

Clips: the hand-made equirectangular scene of the reporting tests (96 frames, 480x240, pixel labels) and a
small dual-fisheye native clip (24 frames, 320x160: the ERP remap runs). Jobs run in this process.
"""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pandas as pd
import pytest

from omnibench import rundir
from omnibench.config import load_config
from omnibench.detectors.baselines import FrameDifferenceDetector
from omnibench.detectors.frontend import FRONT_END_STAGES
from omnibench.runner import work
from omnibench.runner.plan import build_plan, clip_passes, clip_refs
from omnibench.runner.run import execute
from tests.clips.clips_factory import native_clip
from tests.reporting.scene_runs import FRAMES, cache_at, write_scene_clip
from tests.runner.failing_detector import FailingDetector

FISHEYE_FRAMES = 24

DETECTORS = """
  - name: proposed
    params: {processing_width: 320}
  - name: proposed
    label: proposed_th15
    params: {processing_width: 320, min_contour_length: 15}
  - name: con1
    params: {processing_width: 320, init_frames: 10}
  - name: con2
    params: {processing_width: 320, init_frames: 10}
  - name: con3
    params: {processing_width: 320}
  - name: mog2
    params: {processing_width: 320}
  - name: frame_difference
    params: {processing_width: 320, gamma: 1.0}
"""


class FailingForeground(FrameDifferenceDetector):
    """Frame differencing on the shared front end that raises on frame 7 (test component)."""

    def foreground(self, image, frame_index):
        if frame_index == 7:
            raise RuntimeError("synthetic foreground failure on frame 7")
        return super().foreground(image, frame_index)


@pytest.fixture(scope="module")
def clips(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("clips")
    return {"scene": write_scene_clip(root / "scene"),
            "fisheye": native_clip(root / "fisheye", num_frames=FISHEYE_FRAMES, size=(320, 160),
                                   projection="dual_fisheye")}


@pytest.fixture
def test_detectors(request):
    from omnibench import registry

    registry.detectors.names()
    for name, cls in (("failing_raw", FailingDetector), ("failing_foreground", FailingForeground)):
        registry.detectors.add(name, cls, origin="tests")
        request.addfinalizer(lambda name=name: registry.detectors._components.pop(name, None))


def write_config(folder: Path, clips: dict[str, Path], detectors: str, trackers: str = "") -> Path:
    clip_lines = "".join(f"\n  - path: {path}\n    id: {cid}" for cid, path in clips.items())
    text = f"name: onepass\nclips:{clip_lines}\ndetectors:\n{detectors.strip(chr(10))}\n"
    text += trackers + textwrap.dedent(f"""
        evaluation:
          bootstrap: 0
          warmup_frames: 5
          timing_warmup_frames: 2
        report:
          formats: []
        output:
          runs_dir: {folder / 'runs'}
        robustness:
          rescore: false
        """)
    path = folder / "onepass.yaml"
    path.write_text(text)
    return path


TRACKERS = """trackers:
  - name: paper_kalman
    detectors: [proposed, con2]
  - name: sort
    detectors: [mog2]
"""


def plan_of(path: Path, counts: dict[str, int]):
    loaded = load_config(path)
    return loaded, build_plan(loaded, clip_refs(loaded), counts)


def test_the_jobs_of_a_clip_form_one_pass_split_only_to_give_every_worker_one(tmp_path, clips):
    _, plan = plan_of(write_config(tmp_path, clips, DETECTORS), {"scene": FRAMES, "fisheye": FISHEYE_FRAMES})
    passes = clip_passes(plan.detect_jobs, workers=2)
    assert [len(p.jobs) for p in passes] == [7, 7]  # two clips, two workers: one pass per clip
    assert [len(p.groups) for p in passes] == [6, 6]  # the two proposed jobs share a foreground
    assert {p.jobs[0].clip.clip_id for p in passes} == {"scene", "fisheye"}
    assert sorted(j.job_id for p in passes for j in p.jobs) == sorted(j.job_id for j in plan.detect_jobs)
    assert len(clip_passes(plan.detect_jobs, workers=1)) == 2
    four = clip_passes(plan.detect_jobs, workers=4)  # more workers than clips: the passes are halved
    assert [len(p.groups) for p in four] == [3, 3, 3, 3]
    assert [len(p.groups) for p in clip_passes(plan.detect_jobs, workers=1, max_groups=4)] == [4, 2, 4, 2]
    one_clip = [j for j in plan.detect_jobs if j.clip.clip_id == "scene"]
    assert [len(p.groups) for p in clip_passes(one_clip, workers=2)] == [3, 3]


def test_chunks_of_a_clip_are_separate_passes(tmp_path, clips):
    path = write_config(tmp_path, {"scene": clips["scene"]}, DETECTORS)
    loaded = load_config(path, {"executor": {"chunk_frames": 40, "chunk_warmup_frames": 10}})
    plan = build_plan(loaded, clip_refs(loaded), {"scene": FRAMES})
    passes = clip_passes(plan.detect_jobs, workers=1)
    assert len(passes) == 3 and all(len(p.jobs) == 7 for p in passes)
    assert [{(j.start, j.stop, j.chunk_index) for j in p.jobs} for p in passes] == \
        [{(0, 40, 0)}, {(40, 80, 1)}, {(80, 96, 2)}]


def same_tables(job, a: Path, b: Path) -> None:
    """Every table of two job folders is equal, timing tables in their frames and stages only."""
    names = [rundir.DETECTIONS, rundir.PIXELS] + [rundir.tracks_file(t.label) for t in job.trackers]
    for name in names:
        pd.testing.assert_frame_equal(pd.read_parquet(a / name), pd.read_parquet(b / name))
    for name in [rundir.TIMINGS] + [rundir.tracker_timings_file(t.label) for t in job.trackers]:
        keys = ["frame", "stage"]
        pd.testing.assert_frame_equal(pd.read_parquet(a / name)[keys], pd.read_parquet(b / name)[keys])


def test_one_pass_gives_every_detector_the_tables_it_gives_alone(tmp_path, clips):
    _, plan = plan_of(write_config(tmp_path, clips, DETECTORS, TRACKERS),
                      {"scene": FRAMES, "fisheye": FISHEYE_FRAMES})
    for unit in clip_passes(plan.detect_jobs, workers=1):
        dirs = [tmp_path / "pass" / j.job_id for j in unit.jobs]
        results = work.detect_pass(unit, [str(d) for d in dirs])
        assert all(isinstance(r, work.JobDone) for r in results)
        ids = [j.job_id for j in unit.jobs]
        for job, folder in zip(unit.jobs, dirs, strict=True):
            alone = tmp_path / "alone" / job.job_id
            work.detect(job, str(alone))
            same_tables(job, folder, alone)
            if job.detector.name != "frame_difference" and job.clip.clip_id == "scene":
                assert len(pd.read_parquet(folder / rundir.DETECTIONS)) > 0
                assert len(pd.read_parquet(folder / rundir.PIXELS)) == FRAMES
            meta = json.loads((folder / rundir.JOB_META).read_text())
            assert meta["shared_pass"] == ids and 0 < meta["share_seconds"] < meta["seconds"]
            assert ("shared_foreground" in meta) == job.detector.name.startswith("proposed")
            assert "shared_pass" not in json.loads((alone / rundir.JOB_META).read_text())
            # the timing rule: the shared stages carry how many jobs used each measurement
            timings = pd.read_parquet(folder / rundir.TIMINGS)
            by_stage = timings.groupby("stage")["shared_by"].agg(["min", "max"])
            front = by_stage.loc[sorted(FRONT_END_STAGES & set(by_stage.index))]
            assert (front["min"] == front["max"]).all()
            assert (front["min"] == (1 if job.detector.name == "frame_difference" else 6)).all()
            assert by_stage.loc["background"].tolist() == ([2, 2] if job.detector.name == "proposed" else [1, 1])
            assert (by_stage.loc[["morphology", "contours"]] == 1).all().all()
            assert (pd.read_parquet(alone / rundir.TIMINGS)["shared_by"] == 1).all()


def test_a_detector_that_raises_mid_clip_fails_only_its_job(tmp_path, clips, test_detectors):
    detectors = DETECTORS + """
  - name: failing_raw
  - name: failing_foreground
    params: {processing_width: 320}
"""
    _, plan = plan_of(write_config(tmp_path, {"scene": clips["scene"]}, detectors, TRACKERS), {"scene": FRAMES})
    (unit,) = clip_passes(plan.detect_jobs, workers=1)
    dirs = [tmp_path / "pass" / j.job_id for j in unit.jobs]
    results = work.detect_pass(unit, [str(d) for d in dirs])
    failed = {job.detector.name: r.error for job, r in zip(unit.jobs, results, strict=True)
              if isinstance(r, work.JobFailed)}
    assert set(failed) == {"failing_raw", "failing_foreground"}
    assert failed["failing_raw"].startswith("RuntimeError: synthetic failure on frame 5")
    assert failed["failing_foreground"].startswith("RuntimeError: synthetic foreground failure on frame 7")
    for job, result, folder in zip(unit.jobs, results, dirs, strict=True):
        if isinstance(result, work.JobFailed):
            assert not folder.exists()
            continue
        alone = tmp_path / "alone" / job.job_id
        work.detect(job, str(alone))
        same_tables(job, folder, alone)
        # the failed job stopped using the shared front end after frame 7
        shared = pd.read_parquet(folder / rundir.TIMINGS).query("stage == 'gamma'").set_index("frame")["shared_by"]
        if job.detector.name != "frame_difference":
            assert shared.loc[:7].eq(7).all() and shared.loc[8:].eq(6).all()


def test_a_run_reports_the_failed_detectors_and_finishes_the_others(tmp_path, clips, test_detectors):
    detectors = """
  - name: proposed
    params: {processing_width: 320}
  - name: failing_raw
  - name: mog2
    params: {processing_width: 320}
  - name: failing_foreground
    params: {processing_width: 320}
"""
    with cache_at(tmp_path / "cache"):
        outcome = execute(load_config(write_config(tmp_path, {"scene": clips["scene"]}, detectors)), workers=1,
                          quiet=True)
    assert outcome.status == "failed"
    assert sorted(f.component for f in outcome.failures) == ["detector failing_foreground", "detector failing_raw"]
    assert outcome.computed == 4  # two detect and two evaluation jobs
    metrics = json.loads((outcome.run_dir / "metrics.json").read_text())
    assert set(metrics["methods"]) == {"proposed", "mog2"}
    assert metrics["methods"]["proposed"]["timing"]["shared"]["gamma"]["jobs_mean"] > 1
