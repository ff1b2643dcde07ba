"""The project's own regression gate: configs/quick.yaml must not be worse than the committed baselines/quick.json.

Runs the CI smoke config end to end through the command line (``omnibench run --run-dir``,
then ``omnibench check``), as a user's CI would. After an intended change of results,
rewrite the baseline with ``omnibench baseline RUN --out baselines/quick.json --overwrite`` and commit it
with the change (docs/gate.md).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_quick_config_passes_the_committed_baseline(tmp_path):
    run_dir = tmp_path / "run"
    omnibench = [sys.executable, "-c", "from omnibench.cli import main; main()"]
    env = {**os.environ, "OMNIBENCH_CACHE": str(tmp_path / "cache")}  # computed afresh, not read from a cache
    ran = subprocess.run([*omnibench, "run", "configs/quick.yaml", "--run-dir", str(run_dir), "--quiet"], cwd=ROOT,
                         capture_output=True, text=True, env=env)
    assert ran.returncode == 0, ran.stderr[-2000:]
    checked = subprocess.run([*omnibench, "check", str(run_dir), "--baseline", "baselines/quick.json"], cwd=ROOT,
                             capture_output=True, text=True, env=env)
    gate = json.loads((run_dir / "gate.json").read_text())
    assert checked.returncode == 0, checked.stdout[-3000:] + checked.stderr[-2000:]
    assert gate["passed"] and len(gate["rows"]) > 100
