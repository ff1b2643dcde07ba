"""Seed stability of the verdicts: twin runs on disjoint seeds never hold a claim in one and refute it in the other.

A small version of ``configs/sunny.yaml`` / ``configs/sunny_seeds_b.yaml`` (five short, small clips per seed
set, sunny and cloudy, [P]'s four methods, frame subtraction and the paper tracker). With the clustered
intervals, a claim the scenes cannot decide is ``inconclusive`` in both rather than ``holds`` in one and
``does_not_hold`` in the other (``docs/robustness.md``). Timing claims are left out (they depend on the
machine, not the seeds).
"""

from __future__ import annotations

from pathlib import Path

import pytest

import omnibench
from omnibench.evaluation.results import RunEvaluation

pytestmark = pytest.mark.slow


def twin_config(tmp_path: Path, name: str, seeds: list[int]) -> Path:
    clips = "\n".join(f"  - {{synthetic: {'sunny' if i % 2 == 0 else 'cloudy'}, seed: {seed}, seconds: 20, "
                      f"size: 640x320}}" for i, seed in enumerate(seeds))
    path = tmp_path / f"{name}.yaml"
    path.write_text(f"""name: {name}
clips:
{clips}
detectors:
  - name: proposed
  - name: con1
  - name: con2
  - name: con3
  - name: frame_difference
trackers:
  - name: paper_kalman
    detectors: [proposed]
evaluation:
  bootstrap: 300
  warmup_frames: 50
report:
  formats: []
""")
    return path


def test_no_claim_holds_on_one_seed_set_and_is_refuted_on_the_other(tmp_path, monkeypatch):
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    verdicts = []
    for name, seeds in (("twin_a", [1, 2, 3, 4, 5]), ("twin_b", [11, 12, 13, 14, 15])):
        outcome = omnibench.run(twin_config(tmp_path, name, seeds), workers=2, quiet=True,
                                output={"runs_dir": str(tmp_path / "runs")})
        assert outcome.exit_code == 0
        metrics = RunEvaluation.load(outcome.run_dir / "metrics.json")
        verdicts.append({c.id: c.verdict for c in metrics.claims if not c.timing})
    a, b = verdicts
    assert a.keys() == b.keys()
    contradictions = {cid: (a[cid], b[cid]) for cid in a if {a[cid], b[cid]} == {"holds", "does_not_hold"}}
    assert not contradictions, contradictions
