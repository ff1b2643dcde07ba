"""Runner benchmarks (issue 10 acceptance 4): worker scaling, harness overhead, memory vs clip length.

Run with ``make bench`` (or ``pytest benchmarks/test_bench_runner.py --benchmark-enable -s``). Each
benchmark measures its ratio inside one run, so the numbers compare like with like on whatever
machine runs them:

* throughput of 2 workers over 1 on the same jobs (target >= 1.7x on 2 cores);
* harness overhead (decode, records, evaluation, writing) over the detector's own compute (target <= 15 %);
* peak memory of a detect job on a 10-minute clip over a 1-minute clip (target <= 1.2x).

The clips are plain equirect clips with moving boxes written here as raw ``.npy`` frame arrays
(the raw store of synthetic clips; fast to make and to read, so the benchmarks measure the
runner, not the scene renderer or the frame store, docs/frames.md).
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.formats.native import write_native
from omnibench.clips.model import ClipInfo, GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.runner import work
from omnibench.runner.executors import LocalExecutor, SerialExecutor
from omnibench.runner.plan import ClipRef, ComponentRef, DetectJob, EvalJob

SIZE = (640, 320)


def make_clip(folder: Path, frames: int, fps: float = 10.0, objects: int = 6, size: tuple[int, int] = SIZE) -> Path:
    """An equirect clip of textured background with ``objects`` boxes moving at different speeds."""
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(0)
    w, h = size
    background = cv2.GaussianBlur(rng.integers(40, 200, (h, w, 3), dtype=np.uint8), (0, 0), 3)
    store = np.lib.format.open_memmap(folder / "frames.npy", mode="w+", dtype=np.uint8, shape=(frames, h, w, 3))
    gt: dict[int, tuple[GroundTruthObject, ...]] = {}
    speeds = rng.uniform(1.0, 4.0, objects)
    rows = rng.uniform(h * 0.45, h * 0.8, objects)
    for f in range(frames):
        img = background.copy()
        noise = rng.normal(0, 2.0, img.shape)
        img = np.clip(img + noise, 0, 255).astype(np.uint8)
        objs = []
        for k in range(objects):
            x = (20 + 37 * k + speeds[k] * f) % (w - 24)
            y = rows[k]
            cv2.rectangle(img, (int(x), int(y)), (int(x) + 16, int(y) + 24), (20 + 30 * k, 240 - 30 * k, 90), -1)
            objs.append(GroundTruthObject(k + 1, "pedestrian", Box(float(int(x)), float(int(y)), 17.0, 25.0)))
        gt[f] = tuple(objs)
        store[f] = img
    store.flush()
    del store
    info = ClipInfo(clip_id=folder.name, fps=fps, frame_size=size, num_frames=frames, projection="equirect")
    return write_native(folder / "clip.omnibench.json", info, gt, frames=folder / "frames.npy")


def detect_job(clip_path: Path, clip_id: str, detector: str = "proposed", trackers=()) -> DetectJob:
    ref = ClipRef(clip_id, clip_id, "path", str(clip_path))
    n = work.frame_count(ref)
    return DetectJob(f"{clip_id}-{detector}", ref, ComponentRef(detector, {}, detector),
                     tuple(ComponentRef(t, {}, t) for t in trackers), 0, n)


@pytest.fixture(scope="module")
def clips(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("bench-clips")
    return {
        "a": make_clip(root / "clip-a", 300),
        "full_size": make_clip(root / "full-size", 600, size=(1280, 640), objects=20),
        "b": make_clip(root / "clip-b", 300),
        "one_minute": make_clip(root / "one-minute", 600),
        "ten_minutes": make_clip(root / "ten-minutes", 6000),
    }


def _run_jobs(executor, jobs: list[DetectJob], out: Path) -> float:
    t0 = time.perf_counter()
    for job in jobs:
        executor.submit(job.job_id, work.detect, job, str(out / job.job_id), None)
    for _, _, error in executor.results():
        assert error is None, error
    return time.perf_counter() - t0


def test_two_workers_scale_throughput(benchmark, clips, tmp_path):
    jobs = [detect_job(clips[c], f"clip-{c}", d) for c in ("a", "b") for d in ("proposed", "mog2")]
    serial = SerialExecutor()
    t1 = _run_jobs(serial, jobs, tmp_path / "one")
    pool = LocalExecutor(2)
    _run_jobs(pool, jobs[:2], tmp_path / "warm")  # start the worker processes outside the timing
    t2 = benchmark.pedantic(lambda: _run_jobs(pool, jobs, tmp_path / f"two-{time.perf_counter_ns()}"), rounds=1, iterations=1)
    pool.close()
    ratio = t1 / t2
    benchmark.extra_info.update(one_worker_s=t1, two_workers_s=t2, throughput_ratio=ratio)
    print(f"\n1 worker {t1:.1f} s, 2 workers {t2:.1f} s: throughput x{ratio:.2f} (target >= 1.7)")
    assert ratio >= 1.7


def test_harness_overhead_is_small(benchmark, clips, tmp_path):
    job = detect_job(clips["full_size"], "full-size", "proposed", trackers=("paper_kalman",))
    out = tmp_path / "job"
    # a worker imports the detector and tracker stacks once, not once per job: keep that out of the timing
    work.detect(detect_job(clips["a"], "clip-a", "proposed", trackers=("paper_kalman",)), str(tmp_path / "warm"), None)

    def run_all() -> tuple[float, float]:
        t0 = time.perf_counter()
        work.detect(job, str(out), None)
        t_detect = time.perf_counter() - t0
        ev = EvalJob("eval", job.clip, job.detector, job.trackers, (job.job_id,))
        t1 = time.perf_counter()
        work.evaluate(ev, [str(out)], str(tmp_path / "eval"), EvaluationSettings(bootstrap=200).model_dump(mode="json"))
        return t_detect, time.perf_counter() - t1

    t_detect, t_eval = benchmark.pedantic(run_all, rounds=1, iterations=1)
    compute_s = pd.read_parquet(out / "timings.parquet")["ms"].sum() / 1000.0
    tracking_s = pd.read_parquet(out / "timings-paper_kalman.parquet")["ms"].sum() / 1000.0
    overhead = (t_detect - compute_s - tracking_s) + t_eval
    share = overhead / compute_s
    benchmark.extra_info.update(detector_compute_s=compute_s, tracking_s=tracking_s, job_wall_s=t_detect,
                                evaluation_s=t_eval, overhead_share=share)
    print(f"\ndetector {compute_s:.2f} s, tracker {tracking_s:.2f} s, job wall {t_detect:.2f} s, "
          f"evaluation {t_eval:.2f} s: harness overhead {100 * share:.1f} % of detector compute (target <= 15 %)")
    assert share <= 0.15


_MEMORY_PROBE = """
import json, sys
from omnibench.runner import work
from omnibench.runner.plan import ClipRef, ComponentRef, DetectJob
ref = ClipRef("m", "m", "path", sys.argv[1])
n = work.frame_count(ref)
job = DetectJob("m", ref, ComponentRef("proposed", {}, "proposed"), (ComponentRef("paper_kalman", {}, "paper_kalman"),), 0, n)
def hwm_kib():  # this process's own peak resident set (ru_maxrss would carry the parent's over exec)
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1])
work.detect(job, sys.argv[2], None)
print(json.dumps({"frames": n, "peak_kib": hwm_kib()}))
"""


def _peak_memory(clip: Path, out: Path) -> dict:
    res = subprocess.run([sys.executable, "-c", _MEMORY_PROBE, str(clip), str(out)], capture_output=True, text=True,
                         check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def test_job_memory_does_not_grow_with_clip_length(benchmark, clips, tmp_path):
    short = _peak_memory(clips["one_minute"], tmp_path / "short")
    long = benchmark.pedantic(lambda: _peak_memory(clips["ten_minutes"], tmp_path / "long"), rounds=1, iterations=1)
    ratio = long["peak_kib"] / short["peak_kib"]
    benchmark.extra_info.update(one_minute_peak_mib=short["peak_kib"] / 1024, ten_minutes_peak_mib=long["peak_kib"] / 1024,
                                ratio=ratio)
    print(f"\npeak RSS: 1 min {short['peak_kib'] / 1024:.0f} MiB, 10 min {long['peak_kib'] / 1024:.0f} MiB: "
          f"x{ratio:.2f} (target <= 1.2)")
    assert ratio <= 1.2
