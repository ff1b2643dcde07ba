"""Camera speed (issue 3 acceptance 4): dual-fisheye 1280x640 -> ERP 1280x640 per frame vs a bare
``cv2.remap`` with the same maps, and the one-off map build. OpenCV runs on one thread for stable numbers."""

import dataclasses
import itertools
import time

import cv2
import numpy as np
import pytest

from benchmarks.timing import best_ms
from omnibench.camera.bilinear import FixedPointRemap
from omnibench.camera.calibration import DualFisheyeCalibration
from omnibench.camera.dualfisheye import ErpConverter, erp_to_fisheye

SOURCE = (1280, 640)
ERP = (1280, 640)
CALIB = DualFisheyeCalibration.default(SOURCE)


pytestmark = pytest.mark.usefixtures("one_opencv_thread")


@pytest.fixture(scope="module")
def frame():
    rng = np.random.default_rng(0)
    erp = cv2.GaussianBlur(rng.integers(0, 256, (ERP[1], ERP[0], 3), dtype=np.uint8), (0, 0), 1.5)
    return erp_to_fisheye(erp, CALIB)


def test_bench_convert_costs_at_most_1_2x_a_bare_remap(benchmark, frame):
    converter = ErpConverter(CALIB, ERP)
    map1, map2 = converter.maps

    def bare():
        return cv2.remap(frame, map1, map2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)

    benchmark.pedantic(converter.convert, args=(frame,), rounds=30, iterations=1, warmup_rounds=3)
    # the ratio: both measured here, interleaved, best of many (least disturbed by other load)
    convert_ms, bare_ms = [], []
    for _ in range(5):
        convert_ms.append(best_ms(lambda: converter.convert(frame), 40))
        bare_ms.append(best_ms(bare, 40))
    ratio = min(convert_ms) / min(bare_ms)
    benchmark.extra_info.update(convert_ms=min(convert_ms), bare_remap_ms=min(bare_ms), ratio=ratio)
    print(f"\nconvert {min(convert_ms):.2f} ms, bare cv2.remap {min(bare_ms):.2f} ms, ratio {ratio:.3f}")
    assert ratio <= 1.2


def test_bench_compiled_remap_against_cv2_remap(benchmark, frame):
    """The compiled bilinear loop (issue 19) against ``cv2.remap`` with the same maps: the same bytes, its cost ratio."""
    converter = ErpConverter(CALIB, ERP)
    map1, map2 = converter.maps
    remap = FixedPointRemap(map1, map2, frame.shape[:2])
    assert np.array_equal(remap(frame), cv2.remap(frame, map1, map2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT))
    benchmark.pedantic(remap, args=(frame,), rounds=30, iterations=1, warmup_rounds=3)
    compiled_ms, opencv_ms = [], []
    for _ in range(5):
        compiled_ms.append(best_ms(lambda: remap(frame), 40))
        opencv_ms.append(best_ms(lambda: cv2.remap(frame, map1, map2, cv2.INTER_LINEAR,
                                                   borderMode=cv2.BORDER_CONSTANT), 40))
    ratio = min(compiled_ms) / min(opencv_ms)
    benchmark.extra_info.update(compiled_ms=min(compiled_ms), cv2_remap_ms=min(opencv_ms), ratio=ratio)
    print(f"\ncompiled remap {min(compiled_ms):.2f} ms, cv2.remap {min(opencv_ms):.2f} ms, ratio {ratio:.3f}")
    assert ratio < 1.0


def test_bench_bare_remap(benchmark, frame):
    map1, map2 = ErpConverter(CALIB, ERP).maps
    benchmark.pedantic(cv2.remap, args=(frame, map1, map2, cv2.INTER_LINEAR), rounds=30, iterations=1, warmup_rounds=3)


def test_bench_map_build_under_half_a_second(benchmark):
    # a new calibration each round: every build misses the map cache
    counter = itertools.count(1)

    def fresh_calibration():
        lens = dataclasses.replace(CALIB.front, r90=CALIB.front.r90 - 1e-3 * next(counter))
        return (dataclasses.replace(CALIB, front=lens), ERP), {}

    benchmark.pedantic(ErpConverter, setup=fresh_calibration, rounds=5, iterations=1)
    builds = []
    for _ in range(3):
        calib, size = fresh_calibration()[0]
        t0 = time.perf_counter()
        ErpConverter(calib, size)
        builds.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        ErpConverter(calib, size)  # same clip: cached, no rebuild
        assert time.perf_counter() - t0 < 0.01
    benchmark.extra_info["build_s"] = min(builds)
    print(f"\nmap build {min(builds) * 1000:.0f} ms (best of 3)")
    assert min(builds) < 0.5


def test_bench_feathered_convert(benchmark, frame):
    converter = ErpConverter(CALIB, ERP, blend_deg=10.0)
    benchmark.pedantic(converter.convert, args=(frame,), rounds=20, iterations=1, warmup_rounds=2)


def test_bench_erp_to_fisheye(benchmark, frame):
    erp = ErpConverter(CALIB, ERP).convert(frame)
    erp_to_fisheye(erp, CALIB)  # build the inverse maps outside the timing
    benchmark.pedantic(erp_to_fisheye, args=(erp, CALIB), rounds=20, iterations=1, warmup_rounds=2)
