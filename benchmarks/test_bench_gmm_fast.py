"""The compiled Zivkovic GMM (``proposed`` with ``gmm: fast``) against OpenCV's MOG2 (issue 19).

* kernel alone: ms per megapixel per mode of :class:`~omnibench.detectors.zivkovic.ZivkovicGMM`
  and of ``cv2.BackgroundSubtractorMOG2``, colour, K = 5, 1280x640, interleaved frame by frame;
* whole detector (acceptance 1): ``proposed(gmm=fast)`` against the stock OpenCV composition
  (LUT + remap + MOG2 + erode/dilate + findContours, same parameters and frames, one thread,
  CPU time, interleaved frame by frame as in ``test_bench_detectors.py``): ratio <= 0.5;
* per-stage split of both sides (front end = gamma + ERP remap, GMM, morphology, contours),
  CPU time, the same frames interleaved: where the whole-detector ratio comes from (the
  front end's remap is :class:`~omnibench.camera.bilinear.FixedPointRemap` on our side,
  ``cv2.remap`` on the stock side: the same bytes);
* agreement (acceptance 1): the two masks per frame on the front-end images of a sunny and a
  cloudy synthetic clip and of CDnet highway (``OMNIBENCH_DATA``), after the warm-up:
  every frame >= 99.5 % equal pixels; the distribution is printed.

The first compile is cached by numba (``cache=True``) and happens in the warm-up frames,
outside the timings. Run: ``pytest benchmarks -k fast --benchmark-enable``.
"""

from __future__ import annotations

import os
import statistics
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from benchmarks.test_bench_detectors import FRAMES, SIZE, WARMUP, _clip, interleaved_with_stock
from omnibench import registry
from omnibench.clips.camera import converter_for
from omnibench.clips.loader import open_clip, open_manifest
from omnibench.clips.synth.generate import GENERATOR_VERSION, generate_clip
from omnibench.clips.synth.presets import scene_for
from omnibench.detectors.frontend import FrontEnd, gamma_lut
from omnibench.detectors.zivkovic import ZivkovicGMM
from omnibench.runner.run import cache_root

MAX_RATIO = 0.5
MIN_AGREEMENT = 0.995
#: Frames left out of the agreement (the model's start-up, as the evaluation's warm-up).
AGREEMENT_WARMUP = 30
SYNTHETIC_SECONDS = 12.0
ANNOTATIONS = Path(__file__).resolve().parents[1] / "annotations"


def _mog2(k: int = 5):
    model = cv2.createBackgroundSubtractorMOG2(500, 16.0, False)
    model.setNMixtures(k)
    model.setBackgroundRatio(0.9)
    return model


def _erp_frames() -> list[np.ndarray]:
    """The processing images (gamma + ERP) of the detector benchmark's clip."""
    info, frames = _clip()
    front = FrontEnd()
    front.reset(info)
    return [front.prepare(frame, i)[0] for i, frame in enumerate(frames)]


def test_bench_fast_gmm_kernel_ms_per_megapixel_per_mode(benchmark, one_opencv_thread, bench_report):
    images = _erp_frames()
    ours, theirs = ZivkovicGMM(500, 16.0, n_mixtures=5), _mog2(5)
    for image in images[:WARMUP]:
        assert np.array_equal(ours.apply(image), theirs.apply(image))
    t_ours, t_theirs, equal = [], [], []

    def interleaved():
        for image in images:
            start = time.process_time()
            mask = ours.apply(image)
            t_ours.append(time.process_time() - start)
            start = time.process_time()
            expected = theirs.apply(image)
            t_theirs.append(time.process_time() - start)
            equal.append(float(np.mean(mask == expected)))

    benchmark.pedantic(interleaved, rounds=3, iterations=1)
    mpx_modes = SIZE[0] * SIZE[1] / 1e6 * 5
    fast, mog2 = (1000 * statistics.median(t) / mpx_modes for t in (t_ours, t_theirs))
    benchmark.extra_info.update(fast_ms_per_mpx_mode=fast, mog2_ms_per_mpx_mode=mog2, ratio=fast / mog2)
    bench_report(f"GMM kernel, colour K=5 {SIZE[0]}x{SIZE[1]}: fast {fast:.3f} ms/Mpx/mode, MOG2 {mog2:.3f} "
                 f"ms/Mpx/mode, ratio {fast / mog2:.3f}, min mask agreement {min(equal):.6f}")
    assert min(equal) == 1.0


def test_bench_proposed_fast_over_stock_opencv(benchmark, one_opencv_thread, bench_report):
    ours, theirs = interleaved_with_stock(benchmark, {"gmm": "fast"})
    ratio = ours / theirs
    benchmark.extra_info.update(proposed_fast_ms=1000 * ours, stock_ms=1000 * theirs, ratio=ratio)
    bench_report(f"proposed(gmm=fast) {1000 * ours:.2f} ms/frame CPU, stock OpenCV composition "
                 f"{1000 * theirs:.2f} ms/frame CPU, ratio {ratio:.3f} "
                 f"({FRAMES} frames x 3 rounds, colour K=5 {SIZE[0]}x{SIZE[1]}, one thread)")
    assert ratio <= MAX_RATIO


def _timed(times: dict[str, float], name: str, step, *args):
    start = time.process_time()
    value = step(*args)
    times[name] = 1000 * (time.process_time() - start)
    return value


def _stock_stages(info):
    """The calls of :func:`_stock_pipeline`, each stage's CPU time (ms) recorded."""
    lut = gamma_lut(1.5)
    map1, map2 = converter_for(info, SIZE).maps
    mog2 = _mog2(5)
    kernel = cv2.getStructuringElement(cv2.MORPH_RECT, (3, 3))

    def run(frame: np.ndarray) -> dict[str, float]:
        times: dict[str, float] = {}
        erp = _timed(times, "front end", lambda: cv2.remap(cv2.LUT(frame, lut), map1, map2, cv2.INTER_LINEAR,
                                                           borderMode=cv2.BORDER_CONSTANT))
        mask = _timed(times, "background", mog2.apply, erp, None, -1.0)
        mask = _timed(times, "morphology", lambda: cv2.dilate(cv2.erode(mask, kernel), kernel))
        _timed(times, "contours", cv2.findContours, mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        return times

    return run


def _proposed_stages(detector):
    """The stages of ``PipelineDetector.process`` called one by one, each stage's CPU time (ms) recorded."""

    def run(frame: np.ndarray, index: int) -> dict[str, float]:
        times: dict[str, float] = {}
        image, _ = _timed(times, "front end", detector.front.prepare, frame, index)
        mask, _ = _timed(times, "background", detector.foreground, image, index)
        mask = _timed(times, "morphology", detector.morphology, mask)
        _timed(times, "contours", detector.back.detections, mask, detector.front.periodic)
        return times

    return run


STAGES = ("front end", "background", "morphology", "contours")


def test_bench_proposed_fast_stage_split(benchmark, one_opencv_thread, bench_report):
    info, frames = _clip()
    detector = registry.detectors.create("proposed", {"gmm": "fast"})
    detector.reset(info)
    ours_stages, stock = _proposed_stages(detector), _stock_stages(info)
    for i, frame in enumerate(frames[:WARMUP]):
        ours_stages(frame, i)
        stock(frame)
    ours: list[dict[str, float]] = []
    theirs: list[dict[str, float]] = []

    def interleaved():
        for i, frame in enumerate(frames):
            ours.append(ours_stages(frame, i))
            theirs.append(stock(frame))

    benchmark.pedantic(interleaved, rounds=3, iterations=1)
    split = {k: (statistics.median(o[k] for o in ours), statistics.median(t[k] for t in theirs)) for k in STAGES}
    benchmark.extra_info.update({f"{k}_ms": {"fast": a, "stock": b} for k, (a, b) in split.items()})
    bench_report("stage split, median CPU ms (proposed fast / stock): "
                 + ", ".join(f"{k} {a:.2f} / {b:.2f}" for k, (a, b) in split.items()))
    assert split["background"][0] < split["background"][1]


def _synthetic(scene: str, seed: int = 1):
    """A short synthetic clip, rendered once into the cache (keyed by the generator version)."""
    folder = cache_root() / "bench" / f"{scene}-s{seed}-{SYNTHETIC_SECONDS:g}s-g{GENERATOR_VERSION}"
    annotation = folder / "clip.omnibench.json"
    if not annotation.is_file():
        generate_clip(scene_for(scene), folder, seed=seed, seconds=SYNTHETIC_SECONDS)
    return open_clip(annotation)


def _cdnet_highway():
    if not os.environ.get("OMNIBENCH_DATA"):
        pytest.skip("OMNIBENCH_DATA is not set (CDnet highway)")
    return open_manifest(ANNOTATIONS / "cdnet_highway.yaml")


CLIPS = {"sunny": lambda: _synthetic("sunny"), "cloudy": lambda: _synthetic("cloudy"), "cdnet_highway": _cdnet_highway}


@pytest.mark.parametrize("clip_name", list(CLIPS))
def test_bench_fast_mask_agreement(benchmark, one_opencv_thread, bench_report, clip_name):
    clip = CLIPS[clip_name]()
    front = FrontEnd()
    front.reset(clip.info)
    ours, theirs = ZivkovicGMM(500, 16.0, n_mixtures=5), _mog2(5)
    agreement = []

    def run():
        for i, frame in enumerate(clip.frames()):
            image = front.prepare(frame, i)[0]
            equal = float(np.mean(ours.apply(image) == theirs.apply(image)))
            if i >= AGREEMENT_WARMUP:
                agreement.append(equal)

    benchmark.pedantic(run, rounds=1, iterations=1)
    q = np.quantile(agreement, [0.0, 0.01, 0.5])
    benchmark.extra_info.update(frames=len(agreement), min=q[0], p1=q[1], median=q[2],
                                mean=float(np.mean(agreement)))
    bench_report(f"mask agreement fast vs MOG2, {clip_name} ({len(agreement)} frames after {AGREEMENT_WARMUP}, "
                 f"{front.image_size[0]}x{front.image_size[1]}): min {q[0]:.6f}, 1% {q[1]:.6f}, median {q[2]:.6f}, "
                 f"mean {np.mean(agreement):.6f}, frames with every pixel equal "
                 f"{sum(a == 1.0 for a in agreement)}/{len(agreement)}")
    assert min(agreement) >= MIN_AGREEMENT
