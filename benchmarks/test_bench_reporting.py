"""Reporting speed: drawing one overlay frame ([P] Fig. 14 style, 20 detections and tracks at 1280x640)
costs less than encoding that frame with the mp4v writer the renderer uses, so the overlay never dominates
``omnibench render``. Both are measured here, interleaved, best of many; OpenCV on one thread."""

from __future__ import annotations

import cv2
import numpy as np
import pandas as pd
import pytest

from benchmarks.timing import best_ms
from omnibench.camera.seam import Box
from omnibench.clips.model import GroundTruthObject
from omnibench.records import DETECTION_COLUMNS, TRACK_COLUMNS
from omnibench.reporting.render import draw_overlay

W, H, N = 1280, 640, 20


pytestmark = pytest.mark.usefixtures("one_opencv_thread")


@pytest.fixture(scope="module")
def scene():
    rng = np.random.default_rng(0)
    frame = cv2.GaussianBlur(rng.integers(0, 256, (H, W, 3), dtype=np.uint8), (0, 0), 2)
    x, y = rng.uniform(0, W, N), rng.uniform(200, 500, N)
    w, h = rng.uniform(6, 60, N), rng.uniform(10, 40, N)
    dets = pd.DataFrame({"frame": 0, "det": np.arange(N), "x": x, "y": y, "w": w, "h": h, "cx": (x + w / 2) % W,
                         "cy": y + h / 2}).reindex(columns=list(DETECTION_COLUMNS)).fillna(0).astype(DETECTION_COLUMNS)
    tracks = pd.DataFrame({"frame": 0, "track_id": np.arange(1, N + 1), "est_x": (x + w / 2) % W, "est_y": y + h / 2,
                           "det": np.arange(N)}).reindex(columns=list(TRACK_COLUMNS)).fillna(0).astype(TRACK_COLUMNS)
    gt = tuple(GroundTruthObject(i, "vehicle", Box(float(a), float(b), float(c), float(d)))
               for i, (a, b, c, d) in enumerate(zip(x, y, w, h, strict=True)))
    return frame, dets, tracks, gt


def test_bench_overlay_costs_less_than_encoding_the_frame(benchmark, scene, tmp_path):
    frame, dets, tracks, gt = scene
    writer = cv2.VideoWriter(str(tmp_path / "bench.mp4"), cv2.VideoWriter_fourcc(*"mp4v"), 25.0, (W, H))
    assert writer.isOpened()

    def overlay():
        return draw_overlay(frame, dets, tracks, gt, (1.0, 1.0), periodic=True)

    benchmark.pedantic(overlay, rounds=30, iterations=1, warmup_rounds=3)
    draw_ms, encode_ms = [], []
    for _ in range(5):
        draw_ms.append(best_ms(overlay, 30))
        encode_ms.append(best_ms(lambda: writer.write(frame), 30))
    writer.release()
    ratio = min(draw_ms) / min(encode_ms)
    benchmark.extra_info.update(overlay_ms=min(draw_ms), encode_ms=min(encode_ms), ratio=ratio)
    print(f"\noverlay {min(draw_ms):.2f} ms, mp4v encode {min(encode_ms):.2f} ms, ratio {ratio:.3f}")
    assert ratio <= 1.0
