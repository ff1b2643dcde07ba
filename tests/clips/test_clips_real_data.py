"""The two real clips through their manifests (``docs/formats.md``); skipped without OMNIBENCH_DATA."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from omnibench.clips.loader import open_manifest
from omnibench.clips.summary import summarize

ANNOTATIONS = Path(__file__).resolve().parents[2] / "annotations"
pytestmark = pytest.mark.data


def _cli(*args: str, env_root: str | None) -> subprocess.CompletedProcess:
    import os

    env = {k: v for k, v in os.environ.items() if k != "OMNIBENCH_DATA"}
    if env_root is not None:
        env["OMNIBENCH_DATA"] = env_root
    return subprocess.run([sys.executable, "-m", "omnibench", *args], capture_output=True, text=True, env=env,
                          timeout=120)


def test_cdnet_highway_manifest(data_root):
    clip = open_manifest(ANNOTATIONS / "cdnet_highway.yaml")
    info = clip.info
    assert (info.num_frames, info.frame_size, info.evaluated_frames) == (1700, (320, 240), (469, 1700))
    assert info.projection == "perspective" and info.exhaustive and not info.has_track_ids
    summary = summarize(clip)
    # 1231 scored frames with a few cars each: components >= 25 px of the motion label
    assert set(summary.instances) == {"vehicle"}
    assert 4000 < summary.instances["vehicle"] < 6000
    assert summary.annotated_frames > 1100 and summary.distance_bins == {}
    mask = clip.label_mask(999)
    assert mask.shape == (240, 320) and clip.roi.shape == (240, 320)
    assert clip.label_mask(100).max() == 85  # before the temporal ROI everything is "outside ROI"


def test_mot360_manifest(data_root):
    clip = open_manifest(ANNOTATIONS / "mot360_demo.yaml")
    info = clip.info
    assert info.num_frames == 449 and round(info.fps, 2) == 29.97 and info.frame_size == (1280, 720)
    assert info.projection == "equirect" and info.periodic and not info.exhaustive and info.has_track_ids
    summary = summarize(clip)
    assert summary.instances == {"pedestrian": 449} and summary.tracks == {"pedestrian": 1}
    assert summary.seam_crossing == 14
    crossing = [o.box for objs in clip.ground_truth.values() for o in objs if o.box.crosses_seam(1280)]
    assert all(0 <= b.x < 1280 and b.x + b.w > 1280 for b in crossing)  # whole, not cut
    assert clip.ground_truth[377][0].box.as_tuple() == (1277.0, 341.0, 37.0, 129.0)  # gt_mot.txt line 378


def test_cli_inspect_reports_acceptance_numbers(data_root):
    res = _cli("clips", "inspect", str(ANNOTATIONS / "cdnet_highway.yaml"), env_root=str(data_root))
    assert res.returncode == 0, res.stderr
    assert "frames      1700" in res.stdout and "size        320x240" in res.stdout
    assert "evaluated   frames 470-1700 (1-based, inclusive" in res.stdout and "vehicle: " in res.stdout
    res = _cli("clips", "inspect", str(ANNOTATIONS / "mot360_demo.yaml"), env_root=str(data_root))
    assert res.returncode == 0, res.stderr
    assert "frames      449" in res.stdout and "fps         29.97" in res.stdout
    assert "pedestrian: 449 boxes in 1 track" in res.stdout and "seam        14 boxes cross" in res.stdout


def test_missing_data_root_exits_2_saying_where_data_comes_from():
    res = _cli("clips", "inspect", str(ANNOTATIONS / "mot360_demo.yaml"), env_root=None)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "OMNIBENCH_DATA is not set" in lines[0] and "360Tracking" in lines[0]
