"""Tracker speed: ms/frame with ~30 detections per frame (1280 x 640 ERP), and how it scales with the count."""

import time

import numpy as np
import pytest

from omnibench import registry
from omnibench.clips.model import ClipInfo
from omnibench.trackers.scenarios import point_stream

INFO = ClipInfo(clip_id="bench", fps=30.0, frame_size=(1280, 640), num_frames=100, projection="equirect")
FRAMES = 100


def _crowd(n, seed=0):
    """``n`` objects on straight lines in random directions at 0-6 px/frame, 0.7 px noise, 100 frames."""
    rng = np.random.default_rng(seed)
    start = np.column_stack([rng.uniform(0, 1280, n), rng.uniform(120, 520, n)])
    vel = rng.uniform(-6, 6, (n, 2)) * [1.0, 0.3]
    paths = {i + 1: (lambda t, p=start[i], v=vel[i]: (p[0] + v[0] * t, p[1] + v[1] * t)) for i in range(n)}
    return [f.output for f in point_stream(paths, FRAMES, noise_px=0.7, box_px=(14, 30), seed=seed)]


def _lanes(n):
    """``n`` objects on their own horizontal lanes 14 px apart, 1-6 px/frame, crossing the seam but never leaving."""
    paths = {i + 1: (lambda t, i=i: (97.0 * i + (1 + i % 6) * t, 110.0 + 14.0 * i)) for i in range(n)}
    return [f.output for f in point_stream(paths, FRAMES, noise_px=0.7, box_px=(14, 10), seed=n)]


def _run(name, outputs):
    tracker = registry.trackers.create(name)
    tracker.reset(INFO)
    for out in outputs:
        tracker.update(out)


@pytest.mark.parametrize("name", ["paper_kalman", "sort", "s3_multi"])
def test_bench_tracker_ms_per_frame_30_detections(benchmark, name):
    outputs = _crowd(30)
    benchmark.pedantic(_run, args=(name, outputs), rounds=3, iterations=1)
    if benchmark.stats is not None:  # None under --benchmark-disable
        benchmark.extra_info["ms_per_frame"] = benchmark.stats.stats.mean * 1000.0 / FRAMES


def _ms_per_frame(name, outputs, repeats=3):
    """Best-of-``repeats`` process CPU time per frame (robust to other jobs on the machine)."""
    best = np.inf
    for _ in range(repeats):
        t0 = time.process_time()
        _run(name, outputs)
        best = min(best, time.process_time() - t0)
    return best * 1000.0 / len(outputs)


@pytest.mark.parametrize("name", ["paper_kalman", "sort", "s3_multi"])
def test_tracking_time_grows_about_linearly_with_the_detection_count(name):
    small, large = _ms_per_frame(name, _lanes(10)), _ms_per_frame(name, _lanes(30))
    print(f"\n{name}: {small:.2f} ms/frame CPU at 10 detections, {large:.2f} ms/frame CPU at 30 detections")
    assert large / small < 6.0  # 3x the objects: well below the 9x of a quadratic blow-up
