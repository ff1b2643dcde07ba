"""Reading memory does not grow with clip length (``docs/formats.md``), measured in fresh processes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.formats.native import write_native
from omnibench.clips.model import ClipInfo, GroundTruthObject
from tests.clips.clips_factory import write_video

FPS = 15.0
SIZE = (320, 160)
PROBE = Path(__file__).with_name("clips_memory_probe.py")
ROOT = Path(__file__).resolve().parents[2]


def _clip(folder: Path, minutes: float) -> Path:
    """A clip of ``minutes`` at 15 fps: video, two moving objects per frame, a label PNG per frame."""
    n = int(minutes * 60 * FPS)
    folder.mkdir(parents=True)
    write_video(folder / "frames.avi", n, SIZE, FPS)
    labels = folder / "labels"
    labels.mkdir()
    ok, png = cv2.imencode(".png", np.zeros((SIZE[1], SIZE[0]), np.uint8))
    for i in range(n):
        (labels / f"{i:06d}.png").write_bytes(png.tobytes())
    gt = {i: (GroundTruthObject(1 + i // 300, "vehicle", Box(float(i % 300), 60.0, 20.0, 10.0), distance_m=10.0),
              GroundTruthObject(100000 + i // 450, "pedestrian", Box(float((2 * i) % 320), 40.0, 5.0, 15.0)))
          for i in range(n)}
    info = ClipInfo(f"memory-{minutes:g}min", FPS, SIZE, n, "equirect")
    return write_native(folder / "clip.omnibench.json", info, gt, frames="frames.avi", labels="labels")


def _probe(path: Path) -> dict:
    res = subprocess.run([sys.executable, str(PROBE), str(path)], capture_output=True, text=True, cwd=ROOT,
                         timeout=600)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_ten_minute_clip_reads_within_1_2x_the_memory_of_a_one_minute_clip(tmp_path):
    short = _probe(_clip(tmp_path / "one", 1.0))
    long = _probe(_clip(tmp_path / "ten", 10.0))
    assert (short["frames"], long["frames"]) == (900, 9000)
    print(f"\n1 min: {short}\n10 min: {long}")
    # the whole reading process: peak resident memory
    assert long["peak_rss"] <= 1.2 * short["peak_rss"]
    # streaming frames and label masks: allocations do not depend on the clip length
    assert long["stream_traced_peak"] <= 1.2 * short["stream_traced_peak"]
    # resident growth while streaming (decoder buffers included); 4 MiB allowance for allocator noise
    assert long["stream_growth"] <= 1.2 * short["stream_growth"] + 4 * 2**20
