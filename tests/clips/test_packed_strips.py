"""Version 2 of the packed frame store (docs/frames.md, Store layout): frame blocks as strips of rows.

Partial reads (``frames_at(indices, rows)``) give the whole frame's bytes in the strips holding the rows asked
for and zeros elsewhere, decoding only the strips the wanted frames at or after each block need; version-1
stores stay readable; the same frames give the same file bytes; damaged strip blocks and headers are refused
in one line naming the file (and the frame).
"""

from __future__ import annotations

import json
import struct
import zlib

import numpy as np
import pytest

from omnibench.clips.packed import codec
from omnibench.clips.packed.layout import _END, _HEAD, END_BYTES, INDEX_DTYPE, MAGIC, encode_end
from omnibench.clips.packed.noise import NoiseBank, SensorFrame
from omnibench.clips.packed.reader import PackedReader
from omnibench.clips.packed.writer import PackedWriter
from omnibench.clips.sources import PackedSource
from omnibench.errors import OmnibenchError

#: 50 rows in strips of 8: six full strips and a last one of 2 rows.
H, W, PAD, R, INTERVAL, N = 50, 24, 6, 8, 5, 17


def _clean_frames(n: int = N) -> list[np.ndarray]:
    """A textured background, a bright square moving down across strips, and a slow global drift."""
    rng = np.random.default_rng(11)
    background = rng.integers(10, 220, (H, W, 3)).astype(np.int16)
    frames = []
    for k in range(n):
        f = background + (k // 3)
        f[2 + 3 * k:8 + 3 * k, 4:12] = 250
        frames.append(np.clip(f, 0, 255).astype(np.uint8))
    return frames


def _bank() -> tuple[np.ndarray, NoiseBank]:
    signed = np.round(np.random.default_rng(12).normal(0.0, 30.0, (H + PAD, W + PAD, 3))).astype(np.int16)
    return signed, NoiseBank.from_signed(signed)


def _offsets(n: int = N) -> list[tuple[int, int]]:
    return [(k * 5 % PAD, k * 3 % PAD) for k in range(n)]


def _write(path, frames, bank=None, strip_rows: int | None = R):
    writer = PackedWriter(path, (W, H), keyframe_interval=INTERVAL, strip_rows=strip_rows)
    for k, clean in enumerate(frames):
        writer.write(SensorFrame(clean, bank, _offsets()[k]) if bank is not None else clean)
    writer.release()
    return path


@pytest.fixture(params=["noisy", "noise-free"])
def store(request, tmp_path):
    frames = _clean_frames()
    bank = _bank()[1] if request.param == "noisy" else None
    path = _write(tmp_path / "frames.obf", frames, bank)
    full = [PackedReader(path).frame(i) for i in range(N)]
    if bank is not None:  # the frames are the sensor's: clean plus the bank window, saturated
        assert np.array_equal(full[3], bank.add_to(frames[3], _offsets()[3]))
    else:
        assert all(np.array_equal(a, b) for a, b in zip(full, frames, strict=True))
    return path, full


def _strip_mask(rows) -> np.ndarray:
    """Rows of the frame that lie in a strip holding one of ``rows``."""
    mask = np.zeros(H, bool)
    for s in {int(r) // R for r in rows if 0 <= int(r) < H}:
        mask[s * R:(s + 1) * R] = True
    return mask


@pytest.mark.parametrize("seed", range(6))
def test_partial_reads_are_the_whole_frame_in_the_needed_strips_and_zeros_elsewhere(store, seed) -> None:
    path, full = store
    rng = np.random.default_rng(seed)
    indices = sorted(rng.choice(N, size=int(rng.integers(1, 9)), replace=False).tolist())
    rows = {i: rng.integers(-3, H + 3, size=int(rng.integers(0, 12))) for i in indices if rng.random() < 0.85}
    got = list(PackedSource(path).frames_at(indices + [N + 4, -1], rows=rows))
    assert [i for i, _ in got] == indices
    for i, frame in got:
        assert frame.flags.writeable and frame.shape == (H, W, 3)
        if i not in rows:  # a frame without rows is read whole
            assert np.array_equal(frame, full[i]), i
            continue
        mask = _strip_mask(rows[i])
        assert np.array_equal(frame[mask], full[i][mask]), i
        assert not frame[~mask].any(), i


def test_every_row_set_gives_the_whole_frame_and_no_rows_give_zeros(store) -> None:
    path, full = store
    reader = PackedReader(path)
    every = {i: np.arange(H) for i in range(N)}
    for (i, frame), expected in zip(reader.frames_at(range(N), rows=every), full, strict=True):
        assert np.array_equal(frame, expected), i
    for _, frame in reader.frames_at([2, 9], rows={2: [], 9: np.array([-1, H])}):
        assert not frame.any()


def test_each_block_decodes_only_the_strips_of_the_wanted_frames_at_or_after_it(tmp_path, monkeypatch) -> None:
    path = _write(tmp_path / "f.obf", _clean_frames(), _bank()[1])
    reader = PackedReader(path)
    reader._noise_bank()  # the bank's blocks read before counting
    decoded: list[int] = []  # rows decoded, call by call
    original = codec.decompress

    def counting(blob, shape):
        decoded.append(shape[0])
        return original(blob, shape)

    monkeypatch.setattr(codec, "decompress", counting)
    # run 0 (frames 0-4): frame 1 wants strip 0, frame 3 strips 2 and 3 (adjacent: one call)
    # run 2 (frames 10-14): frame 12 wants strip 6, the short last one
    rows = {1: [0, 7], 3: [17, 30], 12: [49]}
    list(reader.frames_at([1, 3, 12], rows=rows))
    assert decoded == [R, 2 * R,   # frames 0, 1: strips 0 and 2-3 (two calls)
                       R, 2 * R,
                       2 * R,      # frames 2, 3: strips 2-3 alone
                       2 * R,
                       2, 2, 2]    # frames 10, 11, 12: strip 6
    decoded.clear()
    list(reader.frames_at([1]))  # without rows: whole frames, one call each
    assert decoded == [H, H]


def _hand_made_v1(path, frames, signed) -> None:
    """A version-1 store written out from its layout: header without ``strip_rows``, one Zstandard frame a block."""
    bank = NoiseBank.from_signed(signed)
    text = json.dumps({"codec": "zstd", "format": "omnibench-frames", "keyframe_interval": INTERVAL,
                       "noise_bank": [H + PAD, W + PAD], "size": [W, H]}, sort_keys=True).encode()
    out = bytearray(_HEAD.pack(MAGIC, 1, len(text)) + text)
    rows = []
    payloads = [(bank.positive, (0, 0)), (bank.negative, (0, 0))]
    payloads += [(f if k % INTERVAL == 0 else np.subtract(f, frames[k - 1]), _offsets()[k])
                 for k, f in enumerate(frames)]
    for payload, (dy, dx) in payloads:
        blob = codec.compress(payload, codec.LEVEL)
        rows.append((len(out), len(blob), zlib.crc32(blob), dy, dx))
        out += blob
    out += encode_end(np.array(rows, dtype=INDEX_DTYPE), len(out), zlib.crc32(text))
    path.write_bytes(bytes(out))


def test_a_version_1_store_reads_as_before(tmp_path) -> None:
    frames = _clean_frames()
    signed, bank = _bank()
    old = tmp_path / "v1.obf"
    _hand_made_v1(old, frames, signed)
    reader = PackedReader(old)
    assert reader.layout.header.version == 1 and reader.layout.header.strip_rows is None
    expected = [bank.add_to(f, o) for f, o in zip(frames, _offsets(), strict=True)]
    assert all(np.array_equal(a, b) for a, b in zip(reader, expected, strict=True))
    assert np.array_equal(reader.frame(13), expected[13])
    # a version-1 frame is one strip: any row of it gives the whole frame
    got = dict(reader.frames_at([3, 7], rows={3: [5], 7: []}))
    assert np.array_equal(got[3], expected[3]) and not got[7].any()
    # the writer still writes version 1 on request, the same bytes
    assert _write(tmp_path / "w1.obf", frames, bank, strip_rows=None).read_bytes() == old.read_bytes()


def test_the_writer_writes_version_2_deterministically(tmp_path) -> None:
    frames, bank = _clean_frames(), _bank()[1]
    a = _write(tmp_path / "a.obf", frames, bank)
    b = _write(tmp_path / "b.obf", [f.copy() for f in frames], NoiseBank(bank.positive.copy(), bank.negative.copy()))
    assert a.read_bytes() == b.read_bytes()
    head = a.read_bytes()[:_HEAD.size]
    assert struct.unpack("<8sII", head)[1] == 2
    header = PackedReader(a).layout.header
    assert header.strip_rows == R and header.strip_bounds[-1] == (48, 50) and len(header.strip_bounds) == 7
    assert a.read_bytes() != _write(tmp_path / "c.obf", frames, bank, strip_rows=16).read_bytes()


def _edit_header_text(path, old: bytes, new: bytes) -> None:
    """Replace ``old`` by ``new`` (same length) in the header text and fix the header's checksum."""
    assert len(old) == len(new)
    data = bytearray(path.read_bytes())
    _, _, text_len = _HEAD.unpack_from(data)
    text = bytes(data[_HEAD.size:_HEAD.size + text_len])
    assert old in text
    text = text.replace(old, new)
    data[_HEAD.size:_HEAD.size + text_len] = text
    index_offset, blocks, index_crc, _, end = _END.unpack_from(data, len(data) - END_BYTES)
    data[len(data) - END_BYTES:] = _END.pack(index_offset, blocks, index_crc, zlib.crc32(text), end)
    path.write_bytes(bytes(data))


def _edit_block(path, frame: int, edit) -> None:
    """Apply ``edit`` to the bytes of frame ``frame``'s block and fix its checksum and the index's."""
    reader = PackedReader(path)
    k = reader.layout.header.bank_blocks + frame
    index = reader.layout.index.copy()
    data = bytearray(path.read_bytes())
    start, length = int(index[k]["offset"]), int(index[k]["length"])
    block = bytearray(data[start:start + length])
    edit(block)
    data[start:start + length] = block
    index[k]["crc"] = zlib.crc32(bytes(block))
    index_offset = len(data) - END_BYTES - len(index) * INDEX_DTYPE.itemsize
    text_crc = _END.unpack_from(data, len(data) - END_BYTES)[3]
    data[index_offset:] = encode_end(index, index_offset, text_crc)
    path.write_bytes(bytes(data))


HEADER_DAMAGES = {
    "no strip rows": (b'"strip_rows"', b'"strip_rowz"', "unreadable header"),
    "zero strip rows": (b'"strip_rows": 8', b'"strip_rows": 0', "unsupported frame store header"),
}


@pytest.mark.parametrize("damage", list(HEADER_DAMAGES))
def test_a_damaged_version_2_header_is_one_line_naming_the_file(tmp_path, damage) -> None:
    path = _write(tmp_path / "f.obf", _clean_frames(), _bank()[1])
    old, new, message = HEADER_DAMAGES[damage]
    _edit_header_text(path, old, new)
    with pytest.raises(OmnibenchError) as e:
        PackedSource(path)
    assert e.value.where == str(path) and message in e.value.what and "\n" not in str(e.value)


def test_a_version_0_store_is_refused(tmp_path) -> None:
    path = _write(tmp_path / "f.obf", _clean_frames(), None)
    path.write_bytes(path.read_bytes()[:8] + struct.pack("<I", 0) + path.read_bytes()[12:])
    with pytest.raises(OmnibenchError, match="format version 0"):
        PackedReader(path)


def _lengths_off(block: bytearray) -> None:
    first = struct.unpack_from("<I", block)[0]
    struct.pack_into("<I", block, 0, first + 1)


def _strip_garbage(block: bytearray) -> None:
    table = 4 * 7
    first = struct.unpack_from("<I", block)[0]
    block[table:table + first] = bytes(range(first)) if first <= 256 else b"\x5a" * first


BLOCK_DAMAGES = {"strip lengths": (_lengths_off, "lengths do not add up"),
                 "strip bytes": (_strip_garbage, "does not decompress")}


@pytest.mark.parametrize("damage", list(BLOCK_DAMAGES))
@pytest.mark.parametrize("read", ["in a row", "partial"])
def test_a_damaged_strip_block_names_the_file_and_the_frame(tmp_path, damage, read) -> None:
    path = _write(tmp_path / "f.obf", _clean_frames(), _bank()[1])
    edit, message = BLOCK_DAMAGES[damage]
    _edit_block(path, 7, edit)
    src = PackedSource(path)
    with pytest.raises(OmnibenchError) as e:
        if read == "in a row":
            list(src)
        else:  # strip 0 is wanted at frame 7, so its block's strip 0 is decoded
            list(src.frames_at([7], rows={7: [1]}))
    assert e.value.where == f"{path} frame 8" and message in e.value.what and "\n" not in str(e.value)
    assert len(dict(src.frames_at([4, 6], rows={6: [1]}))) == 2  # the frames before it still read
