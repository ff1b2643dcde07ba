"""Byte layout of the packed frame store (``frames.obf``): header, blocks, index and end record.

All integers are little-endian. In file order (``docs/frames.md``, "Store layout"):

1. header: ``MAGIC`` (8 bytes), format version (``uint32``), length of the header text
   (``uint32``), then the header text, UTF-8 JSON: ``size`` ``[W, H]``, ``codec``,
   ``keyframe_interval``, ``noise_bank`` (``[Hb, Wb]``, or null for a noise-free sensor) and,
   from version 2, ``strip_rows``;
2. blocks: the noise bank's positive and negative parts (when there is a bank), each one
   Zstandard frame, then one block per frame, a keyframe (the noise-free frame) every
   ``keyframe_interval`` frames from frame 0 and otherwise the difference to the previous
   noise-free frame (``uint8``, modulo 256). In version 2 a frame block holds the frame as
   horizontal strips of ``strip_rows`` rows (the last one shorter), each an independent
   Zstandard frame, after a table of their compressed lengths (one ``uint32`` per strip), so
   that a reader decodes the strips it needs alone; in version 1 it is one Zstandard frame
   (one strip of the whole frame);
3. index: one :data:`INDEX_DTYPE` row per block: offset, length, CRC-32 of the compressed
   bytes, and the frame's noise offset ``(dy, dx)``;
4. end record (:data:`END_BYTES` bytes): offset of the index, number of blocks, CRC-32 of
   the index and of the header text, ``END_MAGIC``. A file without it was truncated or is
   still being written.

Every parse failure raises :class:`~omnibench.errors.OmnibenchError` naming the file, in one line.
"""

from __future__ import annotations

import json
import struct
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from omnibench.errors import OmnibenchError

STORE_SUFFIX = ".obf"
MAGIC = b"OBFRAMES"
END_MAGIC = b"OBFEND\x00\x00"
#: The version the writer writes; every version from 1 up to it is read.
FORMAT_VERSION = 2
#: Rows of a strip of the frame blocks of a version-2 store (docs/frames.md: measured against 40, 160 and 640).
STRIP_ROWS = 80
CODEC = "zstd"
_HEAD = struct.Struct("<8sII")
_END = struct.Struct("<QQII8s")
END_BYTES = _END.size
INDEX_DTYPE = np.dtype([("offset", "<u8"), ("length", "<u4"), ("crc", "<u4"), ("dy", "<u2"), ("dx", "<u2")])
#: Blocks of the noise bank before the frames (positive part, negative part).
BANK_BLOCKS = 2


@dataclass(frozen=True)
class StoreHeader:
    """What the header of a store says.

    Parameters
    ----------
    size : tuple of int
        ``(W, H)`` of the frames.
    keyframe_interval : int
        A keyframe every this many frames, from frame 0.
    bank_shape : tuple of int or None
        ``(Hb, Wb)`` of the noise bank; None when the frames carry no sensor noise.
    strip_rows : int or None
        Rows of a strip of a frame block (version 2); None for a version-1 store, whose
        blocks are one strip of the whole frame.
    codec : str
        Compression of every block (``zstd``).
    """

    size: tuple[int, int]
    keyframe_interval: int
    bank_shape: tuple[int, int] | None
    strip_rows: int | None = STRIP_ROWS
    codec: str = CODEC

    @property
    def version(self) -> int:
        """Format version of the store: 1 without strips, else 2."""
        return 1 if self.strip_rows is None else 2

    @property
    def strip_bounds(self) -> tuple[tuple[int, int], ...]:
        """``(first row, end row)`` of each strip of a frame block, top to bottom."""
        h = self.size[1]
        r = h if self.strip_rows is None else self.strip_rows
        return tuple((y, min(y + r, h)) for y in range(0, h, r))

    @property
    def frame_shape(self) -> tuple[int, int, int]:
        """``(H, W, 3)`` of a frame."""
        return self.size[1], self.size[0], 3

    @property
    def bank_blocks(self) -> int:
        """Blocks before the first frame."""
        return BANK_BLOCKS if self.bank_shape is not None else 0

    def encode(self) -> bytes:
        """Header bytes (magic, version, text)."""
        doc: dict[str, Any] = {"format": "omnibench-frames", "size": list(self.size), "codec": self.codec,
                               "keyframe_interval": self.keyframe_interval,
                               "noise_bank": list(self.bank_shape) if self.bank_shape is not None else None}
        if self.strip_rows is not None:
            doc["strip_rows"] = self.strip_rows
        text = json.dumps(doc, sort_keys=True).encode("utf-8")
        return _HEAD.pack(MAGIC, self.version, len(text)) + text


@dataclass(frozen=True)
class StoreLayout:
    """A parsed store: its header, where the header ends, and the index of its blocks."""

    header: StoreHeader
    header_end: int
    index: np.ndarray  # INDEX_DTYPE rows, bank blocks first

    @property
    def num_frames(self) -> int:
        """Frames in the store."""
        return len(self.index) - self.header.bank_blocks


def encode_end(index: np.ndarray, index_offset: int, header_text_crc: int) -> bytes:
    """The index rows and the end record that close a store whose index starts at ``index_offset``."""
    rows = np.ascontiguousarray(index, dtype=INDEX_DTYPE).tobytes()
    return rows + _END.pack(index_offset, len(index), zlib.crc32(rows), header_text_crc, END_MAGIC)


def header_text_crc(header: bytes) -> int:
    """CRC-32 of the header text (after magic, version and length)."""
    return zlib.crc32(header[_HEAD.size:])


def read_layout(path: Path) -> StoreLayout:
    """Parse and check the header, the end record and the index of the store at ``path``.

    Raises
    ------
    OmnibenchError
        When the file is missing, is not a frame store, was written by a newer format
        version, or is damaged (truncated, index or header fails its checksum, a block
        outside the file, a noise window outside the bank).
    """
    where = str(path)
    if not path.is_file():
        raise OmnibenchError(where, "frame store not found")
    try:
        with open(path, "rb") as fh:
            size = fh.seek(0, 2)
            fh.seek(0)
            head = fh.read(_HEAD.size)
            if len(head) < _HEAD.size or head[:8] != MAGIC:
                raise OmnibenchError(where, "not an omnibench frame store (bad magic bytes)")
            _, version, text_len = _HEAD.unpack(head)
            if version < 1:
                raise OmnibenchError(where, f"damaged frame store: format version {version}")
            if version > FORMAT_VERSION:
                raise OmnibenchError(where, f"frame store format version {version} is newer than this omnibench "
                                     f"reads ({FORMAT_VERSION}); upgrade omnibench or generate the clip again")
            text = fh.read(text_len)
            header_end = _HEAD.size + text_len
            if len(text) != text_len or size < header_end + END_BYTES:
                raise OmnibenchError(where, "damaged frame store: the file ends inside its header (truncated)")
            fh.seek(size - END_BYTES)
            index_offset, blocks, index_crc, text_crc, end = _END.unpack(fh.read(END_BYTES))
            if end != END_MAGIC:
                raise OmnibenchError(where, "damaged frame store: no end record (truncated, or its writer was stopped)")
            if zlib.crc32(text) != text_crc:
                raise OmnibenchError(where, "damaged frame store: the header fails its checksum")
            header = _parse_header(text, version, where)
            index_bytes = blocks * INDEX_DTYPE.itemsize
            if index_offset < header_end or index_offset + index_bytes != size - END_BYTES:
                raise OmnibenchError(where, "damaged frame store: the end record does not match the file's length")
            fh.seek(index_offset)
            rows = fh.read(index_bytes)
    except OSError as exc:
        raise OmnibenchError(where, f"cannot read the frame store: {exc.strerror or exc}") from None
    if zlib.crc32(rows) != index_crc:
        raise OmnibenchError(where, "damaged frame store: the index fails its checksum")
    index = np.frombuffer(rows, INDEX_DTYPE)
    layout = StoreLayout(header, header_end, index)
    _check_index(layout, index_offset, where)
    return layout


def _parse_header(text: bytes, version: int, where: str) -> StoreHeader:
    try:
        doc: Any = json.loads(text.decode("utf-8"))
        w, h = (int(v) for v in doc["size"])
        interval = int(doc["keyframe_interval"])
        bank = doc["noise_bank"]
        bank_shape = None if bank is None else (int(bank[0]), int(bank[1]))
        codec = str(doc["codec"])
        strip_rows = None if version == 1 else int(doc["strip_rows"])
    except (ValueError, KeyError, TypeError, IndexError, UnicodeDecodeError) as exc:
        raise OmnibenchError(where, f"damaged frame store: unreadable header ({type(exc).__name__})") from None
    if codec != CODEC or w <= 0 or h <= 0 or interval <= 0 or (strip_rows is not None and strip_rows <= 0):
        raise OmnibenchError(where, f"unsupported frame store header (codec {codec!r}, size {w}x{h}, "
                             f"keyframe interval {interval}, strip rows {strip_rows})")
    return StoreHeader((w, h), interval, bank_shape, strip_rows, codec)


def _check_index(layout: StoreLayout, index_offset: int, where: str) -> None:
    index, header = layout.index, layout.header
    if layout.num_frames <= 0:
        raise OmnibenchError(where, "damaged frame store: it holds no frames")
    ends = index["offset"].astype(np.int64) + index["length"]
    if np.any(index["offset"] < layout.header_end) or np.any(ends > index_offset):
        raise OmnibenchError(where, "damaged frame store: the index points outside the file")
    frames = index[header.bank_blocks:]
    h, w = header.size[1], header.size[0]
    hb, wb = header.bank_shape if header.bank_shape is not None else (h, w)
    if np.any(frames["dy"].astype(np.int64) + h > hb) or np.any(frames["dx"].astype(np.int64) + w > wb):
        raise OmnibenchError(where, "damaged frame store: a frame's noise window lies outside the noise bank")
