"""A run killed with SIGKILL at seeded moments, then resumed, ends with the metrics of an uninterrupted run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tests.runner.conftest import metrics_of, tiny_config


def _omnibench(args: list[str], env: dict[str, str]) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "omnibench", *args], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, start_new_session=True)


def _every_file_readable(run_dir: Path) -> None:
    for f in run_dir.rglob("*"):
        if f.is_dir():
            continue
        assert not f.name.startswith("."), f"temporary file left behind: {f}"
        if f.suffix == ".json":
            json.loads(f.read_text())
        elif f.suffix == ".parquet":
            pd.read_parquet(f)


@pytest.mark.slow
def test_sigkill_then_resume_gives_the_uninterrupted_metrics(tmp_path):
    env = {**os.environ, "OMNIBENCH_CACHE": str(tmp_path / "ref-cache")}
    cfg = tiny_config(tmp_path, seconds=5)
    ref = _omnibench(["run", str(cfg), "--workers", "2", "--quiet"], env)
    assert ref.wait(timeout=600) == 0, ref.stderr.read().decode()
    (ref_dir,) = list((tmp_path / "runs").iterdir())
    expected = metrics_of(ref_dir)

    rng = np.random.default_rng(7)
    kill_after = sorted(rng.uniform(1.0, 20.0, size=5))
    for k, delay in enumerate(kill_after):
        env_k = {**os.environ, "OMNIBENCH_CACHE": str(tmp_path / f"cache-{k}")}
        runs = tmp_path / f"runs-{k}"
        cfg_dir = tmp_path / f"cfg-{k}"
        cfg_dir.mkdir()
        cfg_k = tiny_config(cfg_dir, seconds=5)
        cfg_k.write_text(cfg_k.read_text().replace(str(cfg_dir / "runs"), str(runs)))
        proc = _omnibench(["run", str(cfg_k), "--workers", "2", "--quiet"], env_k)
        time.sleep(delay)
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)
        dirs = [d for d in runs.iterdir() if (d / "manifest.json").is_file()] if runs.exists() else []
        if not dirs:  # killed before the run had a manifest: nothing to resume, start again
            proc = _omnibench(["run", str(cfg_k), "--workers", "2", "--quiet"], env_k)
            assert proc.wait(timeout=600) == 0
            dirs = list(runs.iterdir())
        (run_dir,) = dirs
        _every_file_readable(run_dir)
        resumed = _omnibench(["run", "--resume", str(run_dir), "--workers", "2", "--quiet"], env_k)
        assert resumed.wait(timeout=600) == 0, resumed.stderr.read().decode()
        _every_file_readable(run_dir)
        assert metrics_of(run_dir) == expected, f"kill point {k} ({delay:.1f} s)"
