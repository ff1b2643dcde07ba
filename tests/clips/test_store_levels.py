"""The packed store's Zstandard level: a fixed camera's clips at level 3, a swaying camera's at 6 (docs/frames.md).

The level changes the stored bytes, never the frames read back.
"""

from __future__ import annotations

import numpy as np

from omnibench.clips.packed import codec
from omnibench.clips.packed.noise import NoiseBank, SensorFrame
from omnibench.clips.packed.reader import PackedReader
from omnibench.clips.packed.writer import PackedWriter
from omnibench.clips.synth.generate import generate_clip
from omnibench.clips.synth.presets import scene_for


def _frames(n: int = 9) -> list[np.ndarray]:
    rng = np.random.default_rng(1)
    background = rng.integers(0, 256, (32, 48, 3)).astype(np.int16)
    out = []
    for k in range(n):
        f = background + k
        f[4:12, 3 * k:3 * k + 8] = 240
        out.append(np.clip(f, 0, 255).astype(np.uint8))
    return out


def test_every_level_reads_back_the_same_frames(tmp_path):
    bank = NoiseBank.from_signed(np.random.default_rng(2).normal(0, 9, (37, 53, 3)).round().astype(np.int16))
    frames = _frames()
    stores = {}
    for level in (codec.FIXED_CAMERA_LEVEL, codec.LEVEL, 1):
        path = tmp_path / f"l{level}.obf"
        writer = PackedWriter(path, (48, 32), keyframe_interval=4, level=level)
        for k, clean in enumerate(frames):
            writer.write(SensorFrame(clean, bank, (k % 5, k % 3)))
        writer.release()
        reader = PackedReader(path)
        stores[level] = [reader.frame(k) for k in range(len(frames))]
        assert all(np.array_equal(reader.clean(k), clean) for k, clean in enumerate(frames))
    assert len({(tmp_path / f"l{level}.obf").read_bytes() for level in stores}) == 3  # the levels did differ
    for level, read in stores.items():
        assert all(np.array_equal(a, b) for a, b in zip(read, stores[codec.LEVEL], strict=True)), level


def test_generate_clip_picks_the_level_by_camera(tmp_path, monkeypatch):
    levels: list[int] = []
    compress = codec.compress

    def recording(array, level=codec.LEVEL):
        levels.append(level)
        return compress(array, level)

    monkeypatch.setattr(codec, "compress", recording)
    picked = {}
    for name in ("sunny", "wind"):
        levels.clear()
        generate_clip(scene_for(name), tmp_path / name, seed=1, seconds=0.3, size=(128, 64))
        picked[name] = set(levels)
    assert picked == {"sunny": {codec.FIXED_CAMERA_LEVEL}, "wind": {codec.LEVEL}}
