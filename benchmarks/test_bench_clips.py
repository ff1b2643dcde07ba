"""Clip reading speed (issue 5): frame streaming against a bare ``cv2.VideoCapture`` loop, and the native
annotation with its rows inline (JSON) or in the Parquet sidecar, at 200 000 objects (about 7 minutes of a
15 fps scene with 30 objects per frame). OpenCV runs on one thread for stable numbers."""

from __future__ import annotations

import time

import cv2
import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.formats.native import read_native, write_native
from omnibench.clips.model import ClipInfo, GroundTruthObject
from omnibench.clips.sources import VideoSource
from tests.clips.clips_factory import write_video

SIZE = (640, 320)
FRAMES = 200
OBJECTS_PER_FRAME = 30
ANNOTATED_FRAMES = 200_000 // OBJECTS_PER_FRAME


pytestmark = pytest.mark.usefixtures("one_opencv_thread")


@pytest.fixture(scope="module")
def video(tmp_path_factory):
    return write_video(tmp_path_factory.mktemp("bench_clips") / "frames.avi", FRAMES, SIZE)


@pytest.fixture(scope="module")
def annotations(tmp_path_factory, video):
    folder = video.parent
    rng = np.random.default_rng(0)
    xs = np.round(rng.uniform(0, SIZE[0], (ANNOTATED_FRAMES, OBJECTS_PER_FRAME)), 2)
    gt = {i: tuple(GroundTruthObject(k, "vehicle" if k % 3 else "pedestrian", Box(float(xs[i, k]), 100.0, 20.0, 12.0),
                                     distance_m=float(5 + k))
                   for k in range(OBJECTS_PER_FRAME)) for i in range(ANNOTATED_FRAMES)}
    write_video(folder / "long.avi", ANNOTATED_FRAMES, (32, 16))
    info = ClipInfo("bench", 15.0, (32, 16), ANNOTATED_FRAMES, "equirect", reference_size=SIZE)
    inline = write_native(folder / "inline.omnibench.json", info, gt, frames="long.avi", parquet=False)
    sidecar = write_native(folder / "sidecar.omnibench.json", info, gt, frames="long.avi", parquet=True)
    return inline, sidecar


def _bare_decode(path) -> int:
    cap = cv2.VideoCapture(str(path))
    n = 0
    while True:
        ok, _ = cap.read()
        if not ok:
            break
        n += 1
    cap.release()
    return n


def _stream(source: VideoSource) -> int:
    return sum(1 for _ in source)


def _best_interleaved(fns, repeats=7) -> list[float]:
    """Best time of each ``fn()``, runs interleaved so that machine load affects all alike."""
    best = [np.inf] * len(fns)
    for _ in range(repeats):
        for k, fn in enumerate(fns):
            t0 = time.perf_counter()
            fn()
            best[k] = min(best[k], time.perf_counter() - t0)
    return best


def test_bench_stream_frames(benchmark, video):
    assert benchmark(_stream, VideoSource(video)) == FRAMES


def test_bench_bare_opencv_decode(benchmark, video):
    assert benchmark(_bare_decode, video) == FRAMES


def test_streaming_overhead_over_bare_opencv_is_below_20_percent(video):
    source = VideoSource(video)
    bare, ours = _best_interleaved([lambda: _bare_decode(video), lambda: _stream(source)])
    print(f"\nbare cv2 {1000 * bare / FRAMES:.2f} ms/frame, VideoSource {1000 * ours / FRAMES:.2f} ms/frame, "
          f"ratio {ours / bare:.3f}")
    assert ours <= 1.20 * bare


def test_bench_native_read_inline_rows(benchmark, annotations):
    inline, _ = annotations
    clip = benchmark.pedantic(read_native, args=(inline,), rounds=2, iterations=1)
    assert sum(len(v) for v in clip.ground_truth.values()) == ANNOTATED_FRAMES * OBJECTS_PER_FRAME


def test_bench_native_read_parquet_sidecar(benchmark, annotations):
    _, sidecar = annotations
    clip = benchmark.pedantic(read_native, args=(sidecar,), rounds=2, iterations=1)
    assert sum(len(v) for v in clip.ground_truth.values()) == ANNOTATED_FRAMES * OBJECTS_PER_FRAME


def test_sidecar_is_smaller_and_reads_the_same(annotations):
    inline, sidecar = annotations
    parquet = sidecar.with_name("sidecar.objects.parquet")
    print(f"\ninline JSON {inline.stat().st_size / 2**20:.1f} MiB, Parquet sidecar {parquet.stat().st_size / 2**20:.1f} MiB")
    assert parquet.stat().st_size < inline.stat().st_size / 2
    assert read_native(inline).ground_truth == read_native(sidecar).ground_truth
