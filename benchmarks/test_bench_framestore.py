"""Frame stores of synthetic clips (docs/frames.md): bytes per minute, write and read time per frame.

Run with ``pytest benchmarks/test_bench_framestore.py --benchmark-enable -s``. Two benchmarks,
on a sunny and a cloudy clip at 1280x640 and 10 fps (``FRAMES`` frames each):

* the candidate stores, on the same rendered frames: lossless codecs on the
  noisy frames, and the noise-free frames compressed (on their own or as frame differences)
  with the noise added back on reading; each candidate's decoded frames are checked equal
  to the renderer's, byte for byte;
* the default store against the raw one, end to end and back to back: ``generate_clip`` into
  each (generation time per frame), then reading every frame back (median and p95 per frame).
  Its size per minute is that of a one-minute clip: the frames' bytes scaled to 600 frames
  plus the noise bank, which a clip stores once (the candidates' sizes leave the bank out).

Targets: at most 150 MB per minute of clip, at most 5 ms to read a frame. Read times are
given twice: wall time (``perf_counter``, inflated by whatever else the machine runs) and
CPU time of this process (``process_time``, all its threads; what the read costs). The
ratios of the second benchmark are measured back to back, alternating the two stores. The
tables go to stdout and ``extra_info``.
"""

from __future__ import annotations

import lzma
import time
import zlib
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np
import pytest

from omnibench.clips.formats.native import read_native
from omnibench.clips.packed import codec
from omnibench.clips.packed.layout import BANK_BLOCKS
from omnibench.clips.packed.noise import SensorFrame
from omnibench.clips.packed.reader import PackedReader
from omnibench.clips.synth.generate import SceneRun, generate_clip, resolve_scene
from omnibench.clips.synth.presets import scene_for

SIZE = (1280, 640)
FPS = 10.0
FRAMES = 100
PRESETS = ("sunny", "cloudy")
TARGET_MB_PER_MIN = 150.0
TARGET_READ_MS = 5.0

Encode = Callable[[np.ndarray], bytes]
Decode = Callable[[bytes], np.ndarray]


def _per_minute(total_bytes: int, frames: int) -> float:
    return total_bytes / frames * FPS * 60 / 1e6


def _stats(ms: list[float]) -> tuple[float, float]:
    return float(np.median(ms)), float(np.percentile(ms, 95))


def _sensor_frames(preset: str) -> list[SensorFrame]:
    scene = resolve_scene(scene_for(preset), FRAMES / FPS, FPS, SIZE)
    return [rendered.sensor for _, rendered, _ in SceneRun(scene, seed=1).frames()]


def _png(level: int) -> tuple[Encode, Decode]:
    def encode(a: np.ndarray) -> bytes:
        return cv2.imencode(".png", a, [cv2.IMWRITE_PNG_COMPRESSION, level])[1].tobytes()
    return encode, lambda b: cv2.imdecode(np.frombuffer(b, np.uint8), cv2.IMREAD_UNCHANGED)


def _bytes_codec(compress: Callable[[bytes], bytes], decompress: Callable[[bytes], bytes]) -> tuple[Encode, Decode]:
    shape = (SIZE[1], SIZE[0], 3)
    return (lambda a: compress(np.ascontiguousarray(a).tobytes()),
            lambda b: np.frombuffer(decompress(b), np.uint8).reshape(shape))


def _pyarrow(c, shape: tuple[int, int, int]) -> tuple[Encode, Decode]:
    return (lambda a: c.compress(np.ascontiguousarray(a), asbytes=True),
            lambda b: np.frombuffer(c.decompress(b, int(np.prod(shape)), asbytes=True), np.uint8).reshape(shape))


def _candidates() -> dict[str, tuple[Encode, Decode]]:
    import pyarrow as pa

    shape = (SIZE[1], SIZE[0], 3)
    lz4 = pa.Codec("lz4_raw")
    return {
        "zlib 1": _bytes_codec(lambda b: zlib.compress(b, 1), zlib.decompress),
        "lzma 0": _bytes_codec(lambda b: lzma.compress(b, preset=0), lzma.decompress),
        "lz4": _pyarrow(lz4, shape),
        "png 1": _png(1),
        "png 3": _png(3),
        "zstd 3": _pyarrow(pa.Codec("zstd", compression_level=3), shape),
        f"zstd {codec.LEVEL} (the store's)": (codec.compress, lambda b: codec.decompress(b, shape)),
    }


def _measure(frames: list[SensorFrame], encode: Encode, decode: Decode, stage: str, delta: bool,
             keyframe_interval: int = 30) -> dict[str, float]:
    """Encode every frame, then decode every frame back to the noisy frame; check the bytes."""
    blobs, write_ms = [], []
    previous = None
    for k, frame in enumerate(frames):
        source = frame.clean if stage == "clean" else frame.image
        t0 = time.perf_counter()
        key = not delta or k % keyframe_interval == 0
        blobs.append(encode(source if key else np.subtract(source, previous)))
        write_ms.append((time.perf_counter() - t0) * 1000)
        previous = source
    read_ms, read_cpu_ms = [], []
    previous = None
    for k, (frame, blob) in enumerate(zip(frames, blobs, strict=True)):
        t0, c0 = time.perf_counter(), time.process_time()
        decoded = decode(blob)
        if delta and k % keyframe_interval:
            decoded = np.add(previous, decoded)
        previous = decoded
        image = frame.bank.add_to(decoded, frame.offset) if stage == "clean" and frame.bank is not None else decoded
        read_ms.append((time.perf_counter() - t0) * 1000)
        read_cpu_ms.append((time.process_time() - c0) * 1000)
        assert np.array_equal(image, frame.image), k
    med, p95 = _stats(read_ms)
    cpu_med, cpu_p95 = _stats(read_cpu_ms)
    return {"mb_per_min": _per_minute(sum(map(len, blobs)), len(frames)), "write_ms": float(np.median(write_ms)),
            "read_ms": med, "read_p95_ms": p95, "read_cpu_ms": cpu_med, "read_cpu_p95_ms": cpu_p95}


@pytest.mark.parametrize("preset", PRESETS)
def test_store_candidates(benchmark, preset):
    frames = _sensor_frames(preset)
    rows: dict[str, dict[str, float]] = {}
    for name, (encode, decode) in _candidates().items():
        if name in ("zlib 1", "png 1", "zstd 3"):  # the noisy frames: a few codecs show that noise does not compress
            rows[f"noisy, {name}"] = _measure(frames, encode, decode, "noisy", delta=False)
        rows[f"noise-free, {name}"] = _measure(frames, encode, decode, "clean", delta=False)
        rows[f"noise-free differences, {name}"] = _measure(frames, encode, decode, "clean", delta=True)
    benchmark.extra_info.update({"preset": preset, "rows": rows})
    print(f"\n{preset}, {SIZE[0]}x{SIZE[1]}, {len(frames)} frames: MB/min | write ms (median) | read ms median | p95"
          " | read CPU ms median | p95")
    for name, r in rows.items():
        print(f"| {name} | {r['mb_per_min']:.0f} | {r['write_ms']:.1f} | {r['read_ms']:.2f} | {r['read_p95_ms']:.2f} | "
              f"{r['read_cpu_ms']:.2f} | {r['read_cpu_p95_ms']:.2f} |")
    benchmark.pedantic(lambda: None, rounds=1)


def _generate(preset: str, out: Path, raw: bool) -> float:
    t0 = time.perf_counter()
    generate_clip(scene_for(preset), out, seed=1, seconds=FRAMES / FPS, fps=FPS, size=SIZE, raw_frames=raw)
    return (time.perf_counter() - t0) * 1000 / FRAMES


def _read(annotation: Path) -> tuple[list[float], list[float]]:
    """Wall and CPU milliseconds of reading each frame of a clip."""
    wall, cpu = [], []
    frames = iter(read_native(annotation).frames())
    while True:
        t0, c0 = time.perf_counter(), time.process_time()
        if next(frames, None) is None:
            return wall, cpu
        wall.append((time.perf_counter() - t0) * 1000)
        cpu.append((time.process_time() - c0) * 1000)


@pytest.mark.parametrize("preset", PRESETS)
def test_default_store_against_raw(benchmark, tmp_path, preset):
    generate_ms = {"raw": [], "packed": []}
    for _ in range(2):  # alternate, so that both see the same load
        for kind in ("raw", "packed"):
            generate_ms[kind].append(_generate(preset, tmp_path / kind, raw=kind == "raw"))
    files = {"raw": tmp_path / "raw" / "frames.npy", "packed": tmp_path / "packed" / "frames.obf"}
    wall: dict[str, list[float]] = {"raw": [], "packed": []}
    cpu: dict[str, list[float]] = {"raw": [], "packed": []}
    for _ in range(3):
        for kind in ("raw", "packed"):
            w, c = _read(tmp_path / kind / "clip.omnibench.json")
            wall[kind] += w
            cpu[kind] += c
    bank = int(PackedReader(files["packed"]).layout.index["length"][:BANK_BLOCKS].sum())
    once = {"raw": 0, "packed": bank}  # bytes a clip stores once, whatever its length (the noise bank)
    rows = {}
    for kind in ("raw", "packed"):
        med, p95 = _stats(wall[kind])
        cpu_med, cpu_p95 = _stats(cpu[kind])
        size = files[kind].stat().st_size
        rows[kind] = {"mb_per_min": (_per_minute(size - once[kind], FRAMES) * 1e6 + once[kind]) / 1e6, "read_ms": med,
                      "read_p95_ms": p95, "read_cpu_ms": cpu_med, "read_cpu_p95_ms": cpu_p95,
                      "generate_ms": float(np.median(generate_ms[kind]))}
    ratio = {k: rows["packed"][k] / max(rows["raw"][k], 1e-9) for k in rows["raw"]}
    benchmark.extra_info.update({"preset": preset, "rows": rows, "packed_over_raw": ratio})
    print(f"\n{preset}, {SIZE[0]}x{SIZE[1]}, {FRAMES} frames: MB per minute of a 1-minute clip | read ms median | p95 | "
          "read CPU ms median | p95 | generate ms/frame")
    for kind, r in {**rows, "packed / raw": ratio}.items():
        print(f"| {kind} | {r['mb_per_min']:.3g} | {r['read_ms']:.3g} | {r['read_p95_ms']:.3g} | "
              f"{r['read_cpu_ms']:.3g} | {r['read_cpu_p95_ms']:.3g} | {r['generate_ms']:.3g} |")
    assert rows["packed"]["mb_per_min"] <= TARGET_MB_PER_MIN
    benchmark.pedantic(lambda: None, rounds=1)
