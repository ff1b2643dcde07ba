"""Detector speed on 1280x640 dual-fisheye -> 1280x640 ERP, one OpenCV thread (issue 6, acceptance 4).

* ms/frame of every registered detector (its whole ``process``: front end, model, back end);
* the per-stage split of ``proposed`` (``extra_info`` and printed);
* ``proposed`` with ``gmm: zivkovic`` against the sum of its stock OpenCV calls on the same frames, measured
  in the same run and interleaved frame by frame (LUT + remap + MOG2.apply + erode +
  dilate + findContours): the harness may add at most 15 %. That ratio uses the process's
  CPU time (``time.process_time``), which other jobs on a shared machine do not inflate.
  Since issue 19 the detector's remap is the compiled
  :class:`~omnibench.camera.bilinear.FixedPointRemap` (the same bytes as ``cv2.remap``, about
  1.5 ms cheaper), so the ratio is below 1 and bounds the harness overhead from above.

Run: ``pytest benchmarks/test_bench_detectors.py --benchmark-enable --benchmark-only -s``.
"""

from __future__ import annotations

import functools
import itertools
import statistics
import time

import cv2
import numpy as np
import pytest

from omnibench import registry
from omnibench.camera.dualfisheye import erp_to_fisheye
from omnibench.clips.camera import calibration_for, converter_for
from omnibench.clips.model import ClipInfo
from omnibench.detectors.frontend import gamma_lut

SIZE = (1280, 640)
FRAMES = 24
WARMUP = 12
#: Fewer rounds for the detectors that cost tens to hundreds of ms per frame.
SLOW = {"sg1999": 4, "lsbp": 4, "gsoc": 6, "gmg": 8}
MAX_OVERHEAD = 1.15
#: Shorter initialisations, so that the measured frames are past them (steady state).
STEADY_STATE = {"con1": {"init_frames": 8}, "con2": {"init_frames": 8}, "gmg": {"initialization_frames": 8}}


@pytest.fixture(autouse=True)
def one_thread():
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    yield
    cv2.setNumThreads(threads)


@functools.cache
def _clip() -> tuple[ClipInfo, tuple[np.ndarray, ...]]:
    """Dual-fisheye frames of a textured ERP scene with three moving boxes and sensor noise."""
    info = ClipInfo("bench", 10.0, SIZE, FRAMES, "dual_fisheye")
    calib = calibration_for(info)
    rng = np.random.default_rng(0)
    coarse = rng.integers(0, 256, (SIZE[1] // 16, SIZE[0] // 16, 3), dtype=np.uint8)
    background = cv2.addWeighted(cv2.resize(coarse, SIZE, interpolation=cv2.INTER_CUBIC), 0.4,
                                 np.full((SIZE[1], SIZE[0], 3), 70, np.uint8), 0.6, 0)
    frames = []
    for t in range(FRAMES):
        erp = np.clip(background + rng.normal(0, 2, background.shape), 0, 255).astype(np.uint8)
        for k, (x0, y0, w, h) in enumerate([(100, 330, 60, 30), (600, 340, 20, 40), (1200, 320, 90, 50)]):
            cols = (np.arange(w) + x0 + (4 + 2 * k) * t) % SIZE[0]
            erp[y0:y0 + h, cols] = (200 + 20 * k, 180, 150 + 30 * ((t // 2) % 2))
        frames.append(erp_to_fisheye(erp, calib))
    return info, tuple(frames)


def _params(label: str) -> tuple[str, dict]:
    return ("proposed", {"gmm": "sg1999"}) if label == "sg1999" else (label, STEADY_STATE.get(label, {}))


LABELS = [*registry.detectors.names(), "sg1999"]


@pytest.mark.parametrize("label", LABELS)
def test_bench_detector_ms_per_frame(benchmark, label):
    name, params = _params(label)
    info, frames = _clip()
    detector = registry.detectors.create(name, params)
    detector.reset(info)
    feed = itertools.cycle(enumerate(frames))
    for _ in range(WARMUP):
        detector.process(*next(feed)[::-1])
    outputs = []

    def step():
        i, frame = next(feed)
        out = detector.process(frame, i)
        if out is not None:
            outputs.append(out)

    benchmark.pedantic(step, rounds=SLOW.get(label, 20), iterations=1, warmup_rounds=0)
    stages = {k: statistics.median(o.stage_ms[k] for o in outputs) for k in outputs[0].stage_ms}
    benchmark.extra_info["stage_ms_median"] = stages
    print(f"\n{label}: stages (median ms) " + ", ".join(f"{k} {v:.2f}" for k, v in stages.items()))


def _stock_pipeline(info: ClipInfo):
    """The stock OpenCV calls of ``proposed`` with its defaults, nothing else."""
    lut = gamma_lut(1.5)
    map1, map2 = converter_for(info, SIZE).maps
    mog2 = cv2.createBackgroundSubtractorMOG2(500, 16.0, False)
    mog2.setNMixtures(5)
    mog2.setBackgroundRatio(0.9)
    kernel = cv2.getStructuringElement(cv2.MORPH_RECT, (3, 3))

    def run(frame: np.ndarray):
        erp = cv2.remap(cv2.LUT(frame, lut), map1, map2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
        mask = cv2.dilate(cv2.erode(mog2.apply(erp, learningRate=-1.0), kernel), kernel)
        return cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)[0]

    return run


def interleaved_with_stock(benchmark, params: dict) -> tuple[float, float]:
    """Median CPU seconds per frame of ``proposed(**params)`` and of :func:`_stock_pipeline`, interleaved frame by frame.

    Both see the same frames after the same warm-up; each frame is timed on one side and then
    on the other, 3 rounds of :data:`FRAMES` frames.
    """
    info, frames = _clip()
    detector = registry.detectors.create("proposed", params)
    detector.reset(info)
    stock = _stock_pipeline(info)
    for i, frame in enumerate(frames[:WARMUP]):
        detector.process(frame, i)
        stock(frame)
    ours, theirs = [], []

    def interleaved():
        for i, frame in enumerate(frames):
            start = time.process_time()
            out = detector.process(frame, i)
            ours.append(time.process_time() - start)
            start = time.process_time()
            contours = stock(frame)
            theirs.append(time.process_time() - start)
            assert len(out.detections) <= len(contours)

    benchmark.pedantic(interleaved, rounds=3, iterations=1)
    return statistics.median(ours), statistics.median(theirs)


def test_bench_proposed_overhead_over_stock_opencv(benchmark):
    ours, theirs = interleaved_with_stock(benchmark, {"gmm": "zivkovic"})
    ratio = ours / theirs
    benchmark.extra_info.update(proposed_ms=1000 * ours, stock_ms=1000 * theirs, ratio=ratio)
    print(f"\nproposed {1000 * ours:.2f} ms/frame CPU, stock OpenCV calls {1000 * theirs:.2f} ms/frame CPU, "
          f"ratio {ratio:.3f}")
    assert ratio <= MAX_OVERHEAD
