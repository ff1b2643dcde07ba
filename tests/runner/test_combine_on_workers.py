"""A run's combination is made on the executor's workers (one job per detector: its run-wide methods and its
clip-by-clip parts) and gives the metrics the runner's own process gives (one worker: everything in the runner's
process)."""

from __future__ import annotations

import textwrap

import omnibench
from omnibench.runner import run as run_module
from tests.runner.conftest import NO_READINGS, metrics_of


def _two_clip_config(tmp_path):
    text = f"""
    name: two-clips
    clips:
      - {{synthetic: sunny, seed: 3, seconds: 4, size: 640x320}}
      - {{synthetic: sunny, seed: 4, seconds: 4, size: 640x320}}
    detectors:
      - name: proposed
        params: {{processing_width: 640}}
    trackers:
      - name: paper_kalman
        detectors: [proposed]
    evaluation:
      bootstrap: 50
      warmup_frames: 10
    report:
      formats: []
    output:
      runs_dir: {tmp_path / 'runs'}
    {NO_READINGS}
    """
    path = tmp_path / "two.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def test_the_clips_parts_made_on_workers_equal_those_made_in_the_runner(tmp_path, shared_cache, monkeypatch):
    cfg = _two_clip_config(tmp_path)
    one = omnibench.run(cfg, workers=1)
    submitted = []
    original = run_module._combine_on

    def recording(pool, *args):
        collect = original(pool, *args)
        submitted.append((pool.workers, collect is not None))
        return collect

    monkeypatch.setattr(run_module, "_combine_on", recording)
    two = omnibench.run(cfg, workers=2, run_dir=tmp_path / "two")
    assert submitted == [(2, True)]  # the detector's part went to the workers
    metrics, alone = metrics_of(two.run_dir), metrics_of(one.run_dir)
    assert set(metrics["by_clip"]) == {"sunny-s3", "sunny-s4"}
    # every number but the real-time claim's load average (the second run computed no job, so it recorded none)
    assert {k: v for k, v in metrics.items() if k != "claims"} == {k: v for k, v in alone.items() if k != "claims"}
    assert [c["verdict"] for c in metrics["claims"]] == [c["verdict"] for c in alone["claims"]]
