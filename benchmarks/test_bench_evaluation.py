"""Speed of evaluation (issue 8 acceptance 5).

A 3600-frame run with 20 objects per frame (ERP 1280x640, seam crossings, misses, false
positives and tracks) is evaluated with detection rate, bootstrap intervals, false
positives, CLEAR-MOT/IDF1 and HOTA. Target: under 5 % of the detector's time on the same
run. The paper's detector is timed on frames of the same size in the same run and
extrapolated to 3600 frames; independently, a detector at 20 ms/frame takes 72 s on 3600
frames, so evaluation must also stay under 3.6 s. Times are process CPU times, which the
other jobs sharing the machine do not inflate.
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.model import Clip, ClipInfo, GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job
from omnibench.records import DETECTION_COLUMNS, TIMING_COLUMNS, TRACK_COLUMNS

FRAMES, OBJECTS, SIZE = 3600, 20, (1280, 640)
DETECTOR_MS_PER_FRAME = 20.0


def synthetic_run(seed: int = 0):
    """Ground truth and record tables of the benchmark run."""
    rng = np.random.default_rng(seed)
    start = rng.uniform([0, 300], [SIZE[0], 400], size=(OBJECTS, 2))
    vel = rng.uniform(-3, 3, size=(OBJECTS, 2)) * [1, 0.02]
    wh = rng.uniform([10, 20], [60, 80], size=(OBJECTS, 2))
    f = np.repeat(np.arange(FRAMES), OBJECTS)
    k = np.tile(np.arange(OBJECTS), FRAMES)
    x = np.mod(start[k, 0] + vel[k, 0] * f, SIZE[0])
    y = start[k, 1] + vel[k, 1] * f
    w, h = wh[k, 0], wh[k, 1]
    dist = rng.uniform(2, 40, size=OBJECTS)[k]
    gt: dict[int, list[GroundTruthObject]] = {}
    for i in range(len(f)):
        gt.setdefault(int(f[i]), []).append(GroundTruthObject(int(k[i]) + 1, "pedestrian" if k[i] % 2 else "vehicle",
                                                              Box(x[i], y[i], w[i], h[i]), distance_m=float(dist[i])))
    info = ClipInfo(clip_id="bench", fps=30.0, frame_size=SIZE, num_frames=FRAMES, projection="equirect")
    clip = Clip(info=info, open_frames=lambda: iter(()), ground_truth=gt)
    keep = rng.random(len(f)) > 0.1
    n_fp = FRAMES * 2
    fd = np.concatenate([f[keep], rng.integers(0, FRAMES, n_fp)])
    dx = np.concatenate([x[keep] + rng.normal(0, 1, keep.sum()), rng.uniform(0, SIZE[0], n_fp)]) % SIZE[0]
    dy = np.concatenate([y[keep], rng.uniform(0, SIZE[1] - 30, n_fp)])
    dw = np.concatenate([w[keep], np.full(n_fp, 20.0)])
    dh = np.concatenate([h[keep], np.full(n_fp, 30.0)])
    tid = np.concatenate([k[keep] + 1 + 100 * (f[keep] // 900), 1000 + np.arange(n_fp)])
    order = np.lexsort((tid, fd))
    fd, dx, dy, dw, dh, tid = fd[order], dx[order], dy[order], dw[order], dh[order], tid[order]
    det = pd.Series(fd).groupby(fd).cumcount().to_numpy()
    cx, cy = np.mod(dx + dw / 2, SIZE[0]), dy + dh / 2
    dets = pd.DataFrame({"frame": fd, "det": det, "x": dx, "y": dy, "w": dw, "h": dh, "cx": cx, "cy": cy,
                         "bx": cx, "by": dy + dh, "contour_length": 20, "area": dw * dh, "score": 1.0}
                        ).astype(DETECTION_COLUMNS)
    tracks = pd.DataFrame({"frame": fd, "track_id": tid, "pred_x": cx + 0.5, "pred_y": cy, "est_x": cx, "est_y": cy,
                           "vx": 0.0, "vy": 0.0, "det": det, "var_x": 1.0, "cov_xy": 0.0, "var_y": 1.0, "age": 1,
                           "misses": 0, "x": dx, "y": dy, "w": dw, "h": dh}).astype(TRACK_COLUMNS)
    stages = ["gamma", "erp", "background", "morphology", "contours", "tracking"]
    timings = pd.DataFrame({"frame": np.repeat(np.arange(FRAMES), len(stages)),
                            "stage": np.tile(stages, FRAMES),
                            "ms": rng.gamma(4.0, 1.0, FRAMES * len(stages)), "shared_by": 1}).astype(TIMING_COLUMNS)
    return clip, dets, tracks, timings


@pytest.fixture(scope="module")
def run_tables():
    return synthetic_run()


def evaluate(tables, settings):
    clip, dets, tracks, timings = tables
    job = evaluate_job(clip, dets, tracks, timings, image_size=SIZE, periodic=True, settings=settings, pixel=None,
                       detector_label="det", tracker_label="trk")
    return combine([job], settings)


def detector_cpu_ms_per_frame(name: str = "proposed", frames: int = 30, warmup: int = 10) -> float:
    """CPU ms/frame of a registered detector on synthetic ERP frames of the benchmark size."""
    import cv2

    from omnibench import registry

    cv2.setNumThreads(1)
    det = registry.detectors.create(name, {})
    det.reset(ClipInfo(clip_id="bench", fps=30.0, frame_size=SIZE, num_frames=frames + warmup, projection="equirect"))
    rng = np.random.default_rng(0)
    background = rng.integers(0, 256, (SIZE[1], SIZE[0], 3), dtype=np.uint8)
    images = []
    for i in range(frames + warmup):
        img = background.copy()
        img[300:340, 20 * i:20 * i + 30] = 255
        images.append(img)
    for i in range(warmup):
        det.process(images[i], i)
    t0 = time.process_time()
    for i in range(warmup, warmup + frames):
        det.process(images[i], i)
    return 1000.0 * (time.process_time() - t0) / frames


def test_bench_evaluation_3600_frames_20_objects(benchmark, run_tables):
    """CPU time (robust on a shared machine) of evaluation vs the paper's detector, measured in this run."""
    settings = EvaluationSettings()

    def timed():
        t0 = time.process_time()
        run = evaluate(run_tables, settings)
        timed.seconds = time.process_time() - t0
        return run

    run = benchmark.pedantic(timed, rounds=1, iterations=1)
    m = run.methods["det+trk"]
    assert 0.85 < m.localisation.recall < 0.95
    assert m.tracking is not None and m.tracking.clear["gt"] == (FRAMES - settings.warmup_frames) * OBJECTS
    detector_s = FRAMES * detector_cpu_ms_per_frame() / 1000.0
    budget_s = FRAMES * DETECTOR_MS_PER_FRAME / 1000.0
    benchmark.extra_info.update({"evaluation_cpu_s": timed.seconds, "detector_cpu_s": detector_s,
                                 "ratio": timed.seconds / detector_s})
    print(f"evaluation {timed.seconds:.2f} s CPU for {FRAMES} frames x {OBJECTS} objects; the proposed detector "
          f"{detector_s:.1f} s CPU on the same frames: {100 * timed.seconds / detector_s:.1f} %; "
          f"{100 * timed.seconds / budget_s:.1f} % of a {DETECTOR_MS_PER_FRAME:.0f} ms/frame detector")
    assert timed.seconds < 0.05 * detector_s
    assert timed.seconds < 0.05 * budget_s
