"""A plugin package from the test tree, installed with pip and run: its jobs are recomputed when its code changes.

``tests/plugins/sample_plugin`` is built and installed with ``pip install --no-deps --target`` into a temporary
folder put on ``PYTHONPATH``, where ``importlib.metadata`` finds its ``omnibench.detectors`` entry point
(``docs/plugins.md``).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PLUGIN = Path(__file__).resolve().parent / "sample_plugin"
NAME = "sample_running_average"

CONFIG = f"""
name: plug
clips:
  - {{synthetic: sunny, seed: 1, seconds: 2, size: 256x128}}
detectors:
  - name: {NAME}
  - name: frame_difference
evaluation:
  warmup_frames: 5
  bootstrap: 50
report:
  formats: []
"""


def omnibench(tmp: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp / "site"), str(ROOT)]),
           "OMNIBENCH_CACHE": str(tmp / "cache")}
    return subprocess.run([sys.executable, "-m", "omnibench", *args], cwd=tmp, env=env, capture_output=True,
                          text=True, timeout=900)


def jobs_of(tmp: Path, run: str) -> tuple[int, int]:
    manifest = json.loads((tmp / run / "manifest.json").read_text())
    return manifest["extra"]["jobs_computed"], manifest["extra"]["jobs_reused"]


def detect_ids(tmp: Path, run: str) -> dict[str, str]:
    """Detector label -> its detect job's id."""
    return {e["detector"]: e["job_id"] for e in json.loads((tmp / run / "jobs.json").read_text())["detect"]}


@pytest.mark.slow
def test_an_installed_plugin_runs_and_its_edited_code_is_recomputed(tmp_path):
    shutil.copytree(PLUGIN, tmp_path / "src", ignore=shutil.ignore_patterns("__pycache__", "*.egg-info", "build"))
    pip = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--quiet", "--target",
                          str(tmp_path / "site"), str(tmp_path / "src")], capture_output=True, text=True, timeout=600)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    assert list((tmp_path / "site").glob("omnibench_sample_plugin-*.dist-info"))

    listed = omnibench(tmp_path, "list", "detectors", NAME, "--json")
    assert listed.returncode == 0, listed.stderr
    entry = json.loads(listed.stdout)
    assert entry["origin"] == "plugin omnibench_sample_plugin.detector:RunningAverageDetector"
    assert [p["name"] for p in entry["params"]][:2] == ["threshold", "rate"]

    (tmp_path / "cfg.yaml").write_text(CONFIG)
    first = omnibench(tmp_path, "run", "cfg.yaml", "--run-dir", "r1")
    assert first.returncode == 0, first.stderr
    computed, reused = jobs_of(tmp_path, "r1")
    assert computed > 0 and reused == 0
    metrics = json.loads((tmp_path / "r1" / "metrics.json").read_text())
    assert NAME in metrics["methods"]

    same = omnibench(tmp_path, "run", "cfg.yaml", "--run-dir", "r2")
    assert same.returncode == 0, same.stderr
    assert jobs_of(tmp_path, "r2") == (0, computed - 1)  # every job reused (the clip's generation is no job now)
    assert "plugin detector" not in same.stderr

    helper = tmp_path / "site" / "omnibench_sample_plugin" / "background.py"
    helper.write_text(helper.read_text().replace("DEFAULT_THRESHOLD = 30", "DEFAULT_THRESHOLD = 40"))
    edited = omnibench(tmp_path, "run", "cfg.yaml", "--run-dir", "r3")
    assert edited.returncode == 0, edited.stderr
    changed = [line for line in edited.stderr.splitlines() if line.startswith("plugin detector")]
    assert changed == [f"plugin detector '{NAME}' (omnibench_sample_plugin.detector): its code changed since the "
                       "last run; its jobs are computed again"]
    again, kept = jobs_of(tmp_path, "r3")
    assert again > 0 and kept > 0 and again + kept == computed - 1  # the plugin's jobs again, the others kept
    before, after = detect_ids(tmp_path, "r1"), detect_ids(tmp_path, "r3")
    assert after["frame_difference"] == before["frame_difference"]
    assert after[NAME] != before[NAME]
