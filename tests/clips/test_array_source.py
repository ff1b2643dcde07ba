"""The raw frame-array source (the lossless store of synthetic clips)."""

from __future__ import annotations

import numpy as np
import pytest

from omnibench.clips.sources import ArraySource, open_source
from omnibench.errors import OmnibenchError


def _array(path, n=6, shape=(16, 32, 3)):
    arr = np.lib.format.open_memmap(path, mode="w+", dtype=np.uint8, shape=(n, *shape))
    rng = np.random.default_rng(1)
    data = rng.integers(0, 256, (n, *shape), dtype=np.uint8)
    arr[:] = data
    arr.flush()
    del arr
    return data


def test_frames_stream_back_exactly(tmp_path):
    data = _array(tmp_path / "f.npy")
    src = open_source(tmp_path / "f.npy", fps=12.5)
    assert isinstance(src, ArraySource) and len(src) == 6 and src.size == (32, 16) and src.fps == 12.5
    frames = list(src())
    assert len(frames) == 6 and all(np.array_equal(a, b) for a, b in zip(frames, data, strict=True))
    assert frames[0].flags.writeable and frames[0].base is None  # private copies, not views of a map


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda p: p.write_bytes(b"garbage"), "not a .npy frame array"),
        (lambda p: np.save(p, np.zeros((3, 4, 5), np.uint8)), "expected uint8 frames of shape (N, H, W, 3)"),
        (lambda p: np.save(p, np.zeros((2, 4, 5, 3), np.float32)), "expected uint8 frames"),
        (lambda p: np.save(p, np.zeros((0, 4, 5, 3), np.uint8)), "expected uint8 frames"),
    ],
)
def test_bad_arrays_are_one_line_errors(tmp_path, make, message):
    path = tmp_path / "bad.npy"
    make(path)
    with pytest.raises(OmnibenchError) as e:
        ArraySource(path)
    assert e.value.where == str(path) and message in e.value.what


def test_truncated_array_names_the_missing_frame(tmp_path):
    _array(tmp_path / "f.npy")
    data = (tmp_path / "f.npy").read_bytes()
    (tmp_path / "t.npy").write_bytes(data[: len(data) - 16 * 32 * 3 - 5])
    src = ArraySource(tmp_path / "t.npy")
    with pytest.raises(OmnibenchError) as e:
        list(src)
    assert e.value.where == f"{tmp_path / 't.npy'} frame 5" and "truncated" in e.value.what
