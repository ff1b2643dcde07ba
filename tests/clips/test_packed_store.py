"""The packed frame store (docs/frames.md): exact round trip, random access, determinism, damaged files."""

from __future__ import annotations

import struct

import cv2
import numpy as np
import pytest

from omnibench.clips.packed.layout import END_BYTES, FORMAT_VERSION
from omnibench.clips.packed.noise import NoiseBank, SensorFrame
from omnibench.clips.packed.reader import PackedReader
from omnibench.clips.packed.writer import PackedWriter
from omnibench.clips.sources import PackedSource, open_source
from omnibench.errors import OmnibenchError

H, W, PAD = 24, 40, 7


def _clean_frames(n: int = 11) -> list[np.ndarray]:
    """A static textured background with a moving bright square and a slow global drift."""
    rng = np.random.default_rng(3)
    background = rng.integers(20, 200, (H, W, 3)).astype(np.int16)
    frames = []
    for k in range(n):
        f = background + (k // 4)
        f[5:12, 2 + 2 * k:9 + 2 * k] = 250
        frames.append(np.clip(f, 0, 255).astype(np.uint8))
    return frames


def _signed_bank(sigma: float = 40.0) -> np.ndarray:
    """A signed noise image loud enough to saturate both ways, with values beyond ±255."""
    bank = np.round(np.random.default_rng(5).normal(0.0, sigma, (H + PAD, W + PAD, 3))).astype(np.int16)
    bank[0, 0] = (300, -300, 255)
    return bank


def _offsets(n: int) -> list[tuple[int, int]]:
    return [(k * 3 % PAD, k * 5 % PAD) for k in range(n)]


def _write(path, frames, bank=None, offsets=None, interval=4):
    writer = PackedWriter(path, (W, H), keyframe_interval=interval)
    for k, clean in enumerate(frames):
        writer.write(SensorFrame(clean, bank, offsets[k]) if bank is not None else clean)
    writer.release()
    return path


def _expected(frames, signed, offsets):
    """Today's sensor step, written out: ``cv2.add(uint8, int16, dtype=CV_8U)`` of the frame and its window."""
    return [cv2.add(f, signed[dy:dy + H, dx:dx + W], dtype=cv2.CV_8U) for f, (dy, dx) in zip(frames, offsets, strict=True)]


@pytest.fixture
def noisy_store(tmp_path):
    frames, signed = _clean_frames(), _signed_bank()
    offsets = _offsets(len(frames))
    path = _write(tmp_path / "frames.obf", frames, NoiseBank.from_signed(signed), offsets)
    return path, _expected(frames, signed, offsets)


def test_the_bank_split_adds_noise_as_cv2_add_does() -> None:
    signed = _signed_bank()
    bank = NoiseBank.from_signed(signed)
    clean = np.random.default_rng(9).integers(0, 256, (H, W, 3), dtype=np.uint8)
    clean[:3] = 0
    clean[-3:] = 255
    for dy, dx in ((0, 0), (PAD, PAD), (3, 5)):
        assert np.array_equal(bank.add_to(clean, (dy, dx)),
                              cv2.add(clean, signed[dy:dy + H, dx:dx + W], dtype=cv2.CV_8U))


def test_frames_read_back_byte_for_byte_in_order_and_one_by_one(noisy_store) -> None:
    path, expected = noisy_store
    src = open_source(path, fps=10)
    assert isinstance(src, PackedSource) and len(src) == len(expected) and src.size == (W, H) and src.fps == 10
    frames = list(src())
    assert all(np.array_equal(a, b) for a, b in zip(frames, expected, strict=True))
    for i in (10, 3, 0, 7, 4, 9):  # any order: keyframes every 4 frames
        assert np.array_equal(src.frame(i), expected[i])
    with pytest.raises(IndexError):
        src.frame(len(expected))


def test_frames_are_fresh_writable_arrays(tmp_path) -> None:
    frames = _clean_frames()
    path = _write(tmp_path / "frames.obf", frames)  # no noise: the stored frames are the frames
    out = []
    for f in PackedSource(path):
        assert f.flags.writeable
        out.append(f.copy())
        f[:] = 0  # a detector scribbling on its frame must not change the next one
    assert all(np.array_equal(a, b) for a, b in zip(out, frames, strict=True))


def test_same_frames_give_the_same_file_bytes(tmp_path) -> None:
    frames, signed = _clean_frames(), _signed_bank()
    offsets = _offsets(len(frames))
    a = _write(tmp_path / "a.obf", frames, NoiseBank.from_signed(signed), offsets)
    b = _write(tmp_path / "b.obf", frames, NoiseBank.from_signed(signed), offsets)
    assert a.read_bytes() == b.read_bytes()


def test_a_bank_window_outside_the_bank_is_refused(tmp_path) -> None:
    writer = PackedWriter(tmp_path / "f.obf", (W, H))
    with pytest.raises(OmnibenchError, match="outside the bank"):
        writer.write(SensorFrame(_clean_frames(1)[0], NoiseBank.from_signed(_signed_bank()), (PAD + 1, 0)))


def _flip(path, at: int) -> None:
    data = bytearray(path.read_bytes())
    data[at] ^= 0xFF
    path.write_bytes(bytes(data))


def _frame_block_start(path) -> int:
    reader = PackedReader(path)
    return int(reader.layout.index[reader.layout.header.bank_blocks + 5]["offset"])


DAMAGES = {
    "truncated": (lambda p: p.write_bytes(p.read_bytes()[:-100]), "no end record"),
    "64 zero bytes": (lambda p: p.write_bytes(b"\0" * 64 + p.read_bytes()[64:]), "not an omnibench frame store"),
    "emptied": (lambda p: p.write_bytes(b""), "not an omnibench frame store"),
    "index byte": (lambda p: _flip(p, p.stat().st_size - END_BYTES - 3), "index fails its checksum"),
    "header byte": (lambda p: _flip(p, 20), "header fails its checksum"),
    "newer version": (lambda p: p.write_bytes(p.read_bytes()[:8] + struct.pack("<I", FORMAT_VERSION + 1)
                                              + p.read_bytes()[12:]), "newer than this omnibench reads"),
    "deleted": (lambda p: p.unlink(), "frame store not found"),
}


@pytest.mark.parametrize("damage", list(DAMAGES))
def test_a_damaged_store_is_a_one_line_error_naming_the_file(noisy_store, damage) -> None:
    path, _ = noisy_store
    edit, message = DAMAGES[damage]
    edit(path)
    with pytest.raises(OmnibenchError) as e:
        PackedSource(path)
    assert e.value.where == str(path) and message in e.value.what and "\n" not in str(e.value)


def test_a_damaged_frame_block_names_the_frame(noisy_store) -> None:
    path, _ = noisy_store
    _flip(path, _frame_block_start(path) + 2)
    src = PackedSource(path)
    frames = iter(src)
    for _ in range(5):
        next(frames)  # frames before the damaged one read fine
    with pytest.raises(OmnibenchError) as e:
        next(frames)
    assert e.value.where == f"{path} frame 6" and "fails its checksum" in e.value.what  # the 6th, counted from 1
    with pytest.raises(OmnibenchError, match="frame 6"):
        src.frame(6)
