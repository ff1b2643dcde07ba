"""Fixtures for runner tests: a tiny synthetic config and an isolated cache."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest

from tests.clips.clips_factory import native_clip

TIMING_KEYS = ("timing", "seconds", "ms", "ms_per_frame", "fps")


#: The ``robustness`` lines of a test config that makes no reading (tests of other things stay fast).
NO_READINGS = "robustness:\n      rescore: false"


def tiny_config(tmp_path: Path, *, seconds: float = 6, extra: str = "", name: str = "tiny",
                second_detector: str = "mog2", readings: bool = False) -> Path:
    """A config with one short low-resolution synthetic clip, two detectors and the paper's tracker.

    Without ``readings`` (or a ``robustness:`` section in ``extra``) the run makes no reading of [P].
    """
    if not readings and "robustness:" not in extra:
        extra = f"{extra}\n    {NO_READINGS}"
    text = f"""
    name: {name}
    clips:
      - synthetic: sunny
        seed: 3
        seconds: {seconds}
        size: 640x320
    detectors:
      - name: proposed
        params: {{processing_width: 640}}
      - name: {second_detector}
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
    {extra}
    """
    path = tmp_path / f"{name}.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def native_clip_config(tmp_path: Path, *, name: str, detector: str, num_frames: int,
                       evaluation: str = "", readings: bool = False) -> Path:
    """A config running one detector on a small native perspective clip (no tracker, Markdown report only).

    ``evaluation`` holds extra ``evaluation:`` lines (for example ``timing_warmup_frames: 10``); without
    ``readings`` the run makes no reading of [P].
    """
    clip = native_clip(tmp_path / "clip", num_frames=num_frames, size=(160, 80), projection="perspective")
    extra = "".join(f"\n      {line.strip()}" for line in evaluation.strip().splitlines())
    text = f"""
    name: {name}
    clips:
      - path: {clip}
    detectors:
      - name: {detector}
    evaluation:
      bootstrap: 0
      warmup_frames: 0{extra}
    report:
      formats: [md]
    output:
      runs_dir: {tmp_path / 'runs'}
    {"" if readings else NO_READINGS}
    """
    path = tmp_path / f"{name}.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def without_timing(obj):
    """A metrics document with every timing field and claim decided by timing removed (they differ between runs)."""
    if isinstance(obj, dict):
        return {k: without_timing(v) for k, v in obj.items()
                if not any(k == t or k.endswith("_" + t) for t in TIMING_KEYS)}
    if isinstance(obj, list):
        return [without_timing(v) for v in obj if not (isinstance(v, dict) and v.get("timing") is True)]
    return obj


def metrics_of(run_dir: Path):
    """The run's metrics.json without timing fields."""
    return without_timing(json.loads((Path(run_dir) / "metrics.json").read_text()))


@pytest.fixture(scope="session")
def shared_cache(tmp_path_factory):
    """One cache directory for the runner tests of a session (the tiny clip is rendered once)."""
    import os

    cache = tmp_path_factory.mktemp("omnibench-cache")
    old = os.environ.get("OMNIBENCH_CACHE")
    os.environ["OMNIBENCH_CACHE"] = str(cache)
    yield cache
    if old is None:
        os.environ.pop("OMNIBENCH_CACHE", None)
    else:
        os.environ["OMNIBENCH_CACHE"] = old
