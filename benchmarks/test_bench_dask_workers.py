"""A run on a dask cluster of separate processes with 1, then 2, worker processes: wall time and their ratio.

``dask scheduler`` and ``dask worker`` processes (one thread each) are started on localhost as
``tests/runner/test_dask_cluster.py`` starts them (:mod:`tests.runner.dask_processes`), and ``omnibench run
--executor dask --address`` runs a slice of ``configs/sweep_cluster.yaml`` against them: its four scenes, their
first :data:`SECONDS` seconds and a smaller sweep (:data:`SWEEP`), about a minute and a half of CPU on one worker.
Each run has a fresh cache of its own, so the clips are generated in the run as well. The benchmark prints the
wall time of each command and of its phases, and the ratio of 1 worker to 2; it asserts only that the metrics of
the two runs are equal (docs/cluster.md). Run with ``make bench BENCH=benchmarks/test_bench_dask_workers.py``;
skipped without the ``distributed`` package.
"""

from __future__ import annotations

import math
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from omnibench.manifest import Manifest, PhaseTime
from tests.runner.conftest import metrics_of
from tests.runner.dask_processes import REPO, dask_cluster, repo_env

pytest.importorskip("distributed")

#: Seconds of each scene of the slice.
SECONDS = 10
#: The slice's sweep: 4 proposed points in 2 foreground passes, 2 points of Con2-R and of Con3-R.
SWEEP = {
    "proposed": {"grid": {"var_threshold": [8, 16], "min_contour_length": [15, 30]}},
    "con2": {"grid": {"difference_threshold": [12, 30]}},
    "con3": {"grid": {"delta": [15, 40]}},
}
#: The worker counts compared, the first being the reference.
WORKERS = (1, 2)


def points() -> int:
    """How many sweep points :data:`SWEEP` has."""
    return sum(math.prod(len(values) for values in entry["grid"].values()) for entry in SWEEP.values())


def slice_config(folder: Path) -> Path:
    """``configs/sweep_cluster.yaml`` cut down to the slice (module docstring), its runs under ``folder / "runs"``."""
    config = yaml.safe_load((REPO / "configs" / "sweep_cluster.yaml").read_text(encoding="utf-8"))
    config["name"] = "sweep_cluster_slice"
    config["description"] = "A slice of configs/sweep_cluster.yaml for the benchmark of 1 against 2 dask workers"
    config["clips"] = [{**clip, "seconds": SECONDS} for clip in config["clips"]]
    config["detectors"] = [d for d in config["detectors"] if d["name"] in SWEEP]
    config["sweep"] = SWEEP
    config["evaluation"] = {**config.get("evaluation", {}), "bootstrap": 200}
    config["robustness"] = {"rescore": False}
    config["report"] = {"formats": []}
    config["executor"] = {"kind": "dask"}
    config["output"] = {"runs_dir": str(folder / "runs")}
    path = folder / "sweep_cluster_slice.yaml"
    path.write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
    return path


@dataclass(frozen=True)
class ClusterRun:
    """One ``omnibench run`` against a cluster: its worker processes, wall seconds, run directory and phases."""

    workers: int
    wall_s: float
    run_dir: Path
    phases: tuple[PhaseTime, ...]


def run_on_cluster(folder: Path, workers: int) -> ClusterRun:
    """Start a scheduler and ``workers`` worker processes with a fresh cache, and run the slice against them."""
    folder.mkdir(parents=True)
    config = slice_config(folder)
    cache = {"OMNIBENCH_CACHE": str(folder / "cache")}
    with dask_cluster(folder, workers, env=cache) as (address, procs):
        t0 = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "omnibench", "run", str(config), "--executor", "dask",
                               "--address", address, "--quiet"], env=repo_env(cache), cwd=folder,
                              capture_output=True, text=True, timeout=3600)
        wall = time.perf_counter() - t0
        assert done.returncode == 0, done.stderr[-3000:]
        assert all(p.poll() is None for p in procs), "a dask process ended during the run"
    (metrics,) = (folder / "runs").glob("*/metrics.json")
    return ClusterRun(workers, wall, metrics.parent, Manifest.load(metrics.parent).phases)


def test_one_and_two_dask_workers(benchmark, bench_report, tmp_path):
    runs = benchmark.pedantic(lambda: [run_on_cluster(tmp_path / f"workers-{n}", n) for n in WORKERS],
                              rounds=1, iterations=1)
    reference = runs[0]
    assert all(metrics_of(run.run_dir) == metrics_of(reference.run_dir) for run in runs[1:])
    bench_report(f"dask cluster of separate processes (configs/sweep_cluster.yaml slice: 4 scenes x {SECONDS} s, "
                 f"{points()} sweep points; fresh cache each):")
    for run in runs:
        cpu = sum(p.cpu_s for p in run.phases)
        split = ", ".join(f"{p.name} {p.wall_s:.1f}" for p in run.phases if p.wall_s >= 0.05)
        bench_report(f"  {run.workers} worker(s): {run.wall_s:6.1f} s wall ({cpu:.1f} s CPU; phases, s: {split}); "
                     f"1 worker / {run.workers}: {reference.wall_s / run.wall_s:.2f}x")
    benchmark.extra_info.update({f"wall_s_{run.workers}": run.wall_s for run in runs})
