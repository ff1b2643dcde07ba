"""Sweep points that differ only in back-end parameters share one foreground pass (``docs/sweeps.md``).

The clip is the hand-made equirectangular scene of the reporting tests (96 frames, 480x240, moving objects
with pixel labels); runs use one worker, so the jobs run in this process and the GMM can be counted.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import pandas as pd
import pytest

from omnibench import rundir
from omnibench.config import load_config
from omnibench.detectors.zivkovic import ZivkovicGMM
from omnibench.runner import work
from omnibench.runner.plan import shared_passes
from omnibench.runner.run import execute
from omnibench.sweeps.points import load_points
from tests.reporting.scene_runs import FRAMES, cache_at, write_scene_clip

SWEEP = """
sweep:
  proposed:
    grid: {{var_threshold: [12, 24], min_contour_length: [3, 7, 15, 30]}}
    trackers: true
{more}
"""


def sweep_config(folder: Path, clip: Path, more: str = "", grid: str = "") -> Path:
    text = f"""
    name: shared
    clips:
      - path: {clip}
        id: scene
    detectors:
      - name: proposed
      - name: con2
      - name: con3
    trackers:
      - name: paper_kalman
        detectors: [proposed]
    evaluation:
      bootstrap: 20
      warmup_frames: 10
    report:
      formats: []
    output:
      runs_dir: {folder / 'runs'}
    robustness:
      rescore: false
    """
    sweep = grid or SWEEP.format(more=more)
    path = folder / "shared.yaml"
    path.write_text(textwrap.dedent(text) + textwrap.dedent(sweep))
    return path


MORE = """
  con2:
    grid: {morph_iterations: [0, 1], difference_threshold: [15, 30]}
  con3:
    grid: {min_area: [0, 40], group_gap: [null, 3]}
"""


@pytest.fixture(scope="module")
def clip(tmp_path_factory) -> Path:
    return write_scene_clip(tmp_path_factory.mktemp("scene"))


class CountingGMM(ZivkovicGMM):
    """ZivkovicGMM counting its applications (one per frame of a pass)."""

    applied = 0

    def apply(self, *args, **kwargs):
        CountingGMM.applied += 1
        return super().apply(*args, **kwargs)


def test_back_end_variants_group_into_passes_of_one_foreground(tmp_path, clip):
    loaded = load_config(sweep_config(tmp_path, clip, MORE))
    from omnibench.runner.plan import build_plan, clip_refs

    plan = build_plan(loaded, clip_refs(loaded), {"scene": FRAMES})
    passes = shared_passes(plan.detect_jobs)
    sizes = {p.jobs[0].detector.label.split("[")[0] + f"[{i}]": len(p.jobs) for i, p in enumerate(passes)}
    # proposed: 2 GMM thresholds x 4 T_h; con2: 2 thresholds x 2 m; con3: min_area and group_gap are both back end
    assert sorted(sizes.values()) == [2, 2, 4, 4, 4]
    assert len(passes) == 5 and sum(sizes.values()) == len(plan.detect_jobs) == 16
    for p in passes:
        fronts = {tuple(sorted((k, v) for k, v in j.detector.params.items()
                               if k not in ("min_contour_length", "morph_iterations", "min_area", "group_gap")))
                  for j in p.jobs}
        assert len(fronts) == 1


def test_a_sweep_of_4_back_end_x_2_gmm_variants_applies_the_gmm_twice_per_frame(tmp_path, clip, monkeypatch):
    monkeypatch.setattr("omnibench.detectors.proposed.ZivkovicGMM", CountingGMM)
    CountingGMM.applied = 0
    with cache_at(tmp_path / "cache"):
        first = execute(load_config(sweep_config(tmp_path, clip)), workers=1, quiet=True)
        assert first.status == "finished" and first.computed == 20  # 8 + con2 + con3: 10 detect, 10 evaluation
        assert CountingGMM.applied == 2 * FRAMES  # two passes' worth: one per GMM threshold
        points = load_points(first.run_dir)
        assert len(points) == 8 and {p.method for p in points} == {"proposed"}
        metrics = (first.run_dir / "metrics.json").read_text()
        assert all(f'"{p.label}"' in metrics and f'"{p.label}+paper_kalman"' in metrics for p in points)
        again = execute(load_config(sweep_config(tmp_path, clip)), workers=1, quiet=True)
        assert again.computed == 0 and again.reused == 20 and CountingGMM.applied == 2 * FRAMES
        # two more back-end variants of one GMM threshold: only they are computed, in one pass
        wider = SWEEP.format(more="").replace("[3, 7, 15, 30]", "[3, 7, 15, 30, 45, 60]")
        grown = execute(load_config(sweep_config(tmp_path, clip, grid=wider)), workers=1, quiet=True)
        assert grown.computed == 8 and grown.reused == 20  # 4 new detect + 4 new evaluation jobs
        assert CountingGMM.applied == 4 * FRAMES


@pytest.mark.slow
def test_the_shared_pass_gives_each_job_the_tables_it_gives_alone(tmp_path, clip):
    with cache_at(tmp_path / "cache"):
        loaded = load_config(sweep_config(tmp_path, clip, MORE))
        outcome = execute(loaded, workers=1, quiet=True)
        assert outcome.status == "finished"
    jobs = sorted(p for p in (outcome.run_dir / rundir.JOBS_DIR).iterdir()
                  if (p / rundir.DETECTIONS).is_file())
    assert len(jobs) == 16
    from omnibench.runner.inputs import keyed_ref
    from omnibench.runner.plan import build_plan, clip_refs

    # the run's job ids: its real clip keyed by the fingerprints of its files, as the runner keys it
    refs = [keyed_ref(ref, work.survey(ref).inputs, tmp_path / "inputs")[0] for ref in clip_refs(loaded)]
    plan = build_plan(loaded, refs, {"scene": FRAMES})
    shared = [p for p in shared_passes(plan.detect_jobs) if len(p.jobs) > 1]
    assert len(shared) == 5
    for unit in shared:
        background = []
        for job in unit.jobs:
            alone = tmp_path / "alone" / job.job_id
            work.detect(job, str(alone))
            placed = rundir.job_dir(outcome.run_dir, job.job_id)
            names = [rundir.DETECTIONS, rundir.PIXELS] + [rundir.tracks_file(t.label) for t in job.trackers]
            for name in names:
                pd.testing.assert_frame_equal(pd.read_parquet(placed / name), pd.read_parquet(alone / name))
            assert len(pd.read_parquet(placed / rundir.DETECTIONS)) > 0
            timings = pd.read_parquet(placed / rundir.TIMINGS)
            keys = ["frame", "stage"]
            assert timings[keys].equals(pd.read_parquet(alone / rundir.TIMINGS)[keys])
            background.append(timings[timings["stage"] == "background"].reset_index(drop=True))
        # timing rule: every job of a pass reports the shared stages' times of that pass (what they cost it)
        assert all(b.equals(background[0]) for b in background) and (background[0]["ms"] > 0).all()


def test_every_detector_declares_back_end_parameters_it_has_and_can_share():
    from omnibench import registry

    sharing = []
    for info in registry.detectors.infos():
        declared = info.cls.backend_parameters
        assert declared <= {p.name for p in info.params}, info.name
        if declared:
            sharing.append(info.name)
            assert all(callable(getattr(info.cls, m, None))
                       for m in ("foreground_pass", "flush_foreground", "backend_pass")), info.name
    assert {"proposed", "con1", "con2", "con3", "mog2"} <= set(sharing)
    assert registry.detectors.get("con3").cls.backend_parameters >= {"min_area", "group_gap", "min_contour_length"}
