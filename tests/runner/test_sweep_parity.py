"""A sweep run end to end: dask parity (``docs/sweeps.md``), the sweep command, validate's counts."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest

from omnibench.cli import main
from omnibench.config import load_config
from omnibench.runner.run import execute
from tests.reporting.scene_runs import write_scene_clip
from tests.runner.conftest import metrics_of


def sweep_config(folder: Path) -> Path:
    clip = write_scene_clip(folder / "clip")
    text = f"""
    name: sweep_parity
    clips:
      - path: {clip}
        id: scene
    detectors:
      - name: proposed
      - name: con1
    trackers:
      - name: paper_kalman
        detectors: [proposed]
    sweep:
      proposed:
        grid: {{var_threshold: [12, 24], min_contour_length: [7, 30]}}
        include_base: true
      con1:
        sample: latin_hypercube
        points: 2
        seed: 1
        space: {{background_threshold: {{low: 15, high: 45}}}}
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
    path = folder / "sweep.yaml"
    path.write_text(textwrap.dedent(text))
    return path


@pytest.mark.slow
def test_a_sweep_gives_the_same_metrics_serially_on_two_workers_and_on_dask(tmp_path, shared_cache):
    loaded = load_config(sweep_config(tmp_path))
    one = execute(loaded, workers=1, quiet=True)
    two = execute(loaded, workers=2, force=True, quiet=True)
    dask = execute(loaded, workers=2, executor="dask", force=True, quiet=True)
    assert one.status == two.status == dask.status == "finished"
    assert two.computed == dask.computed == 14  # 5 proposed + 2 con1 detect jobs, as many evaluations
    assert json.loads((dask.run_dir / "manifest.json").read_text())["extra"]["executor"] == "dask"
    methods = metrics_of(one.run_dir)["methods"]
    assert len(methods) == 8 and "proposed" in methods and "proposed+paper_kalman" in methods
    assert metrics_of(one.run_dir) == metrics_of(two.run_dir) == metrics_of(dask.run_dir)
    for run in (one, two, dask):
        assert (run.run_dir / "sweep_points.json").read_text() == (one.run_dir / "sweep_points.json").read_text()


def test_validate_counts_points_and_jobs(tmp_path, capsys):
    path = sweep_config(tmp_path)
    main(["validate", str(path)])
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith(f"{path}: valid (1 clips, 2 detectors, 1 trackers; hash ")
    assert out[1] == ("sweep: 6 points (proposed 4, con1 2); the run has 7 detectors and 1 trackers: "
                      "7 detect jobs and 7 evaluation jobs")


def test_the_sweep_command_refuses_a_config_without_a_sweep(capsys):
    quick = Path(__file__).resolve().parents[2] / "configs" / "quick.yaml"
    with pytest.raises(SystemExit) as exit_info:
        main(["sweep", str(quick)])
    err = capsys.readouterr().err.strip().splitlines()
    assert exit_info.value.code == 2 and err == [f"error: {quick}: has no sweep: section (run it with omnibench run)"]


def test_a_sweep_run_resumes_from_its_manifest_with_the_same_points(tmp_path, shared_cache):
    from omnibench import rundir

    first = execute(load_config(sweep_config(tmp_path)), workers=1, quiet=True)
    points = (first.run_dir / "sweep_points.json").read_text()
    metrics = metrics_of(first.run_dir)
    (first.run_dir / "sweep_points.json").unlink()
    (first.run_dir / "metrics.json").unlink()
    resumed = execute(rundir.resume_config(first.run_dir), run_dir=first.run_dir, workers=1, quiet=True)
    assert resumed.status == "finished" and resumed.computed == 0 and resumed.reused == 14
    assert (first.run_dir / "sweep_points.json").read_text() == points and metrics_of(first.run_dir) == metrics
