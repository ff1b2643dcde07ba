"""Append frames to a packed frame store: keyframes and frame differences of the noise-free frames, Zstandard.

A synthetic clip's noise-free frames change little from one frame to the next (the
background is static and most actors cover a small part of the image), so the
difference of consecutive frames is mostly zeros and compresses five to ten times better than
a frame on its own; a keyframe every :data:`KEYFRAME_INTERVAL` frames bounds the work of
reading frame ``i`` alone. Each frame block holds its frame as strips of
:data:`~omnibench.clips.packed.layout.STRIP_ROWS` rows, each its own Zstandard frame, so that a reader
decodes the rows it needs alone (format version 2). Measurements and the choices: ``docs/frames.md``.
"""

from __future__ import annotations

import zlib
from dataclasses import replace
from pathlib import Path

import numpy as np

from omnibench.clips.packed import codec
from omnibench.clips.packed.layout import (
    BANK_BLOCKS,
    END_BYTES,
    INDEX_DTYPE,
    STRIP_ROWS,
    StoreHeader,
    encode_end,
    header_text_crc,
)
from omnibench.clips.packed.noise import NoiseBank, SensorFrame
from omnibench.errors import OmnibenchError, StorageError, os_error

#: A keyframe every this many frames (3 s at 10 fps).
KEYFRAME_INTERVAL = 30
#: Upper estimate of a frame's share of its raw size ``W·H·3``, keyframes included: the
#: largest measured preset (``wind``, a swaying camera) stores about 1/10 (``docs/frames.md``).
FRAME_SHARE = 1 / 8


def estimated_store_bytes(num_frames: int, size: tuple[int, int], bank_shape: tuple[int, int] | None) -> int:
    """Bytes a packed store of ``num_frames`` frames of ``size`` ``(W, H)`` takes at most, as measured.

    For the disk-space check before a clip is generated (``docs/frames.md``, "Disk space").
    """
    w, h = size
    # the bank at its raw size: it compresses to about a third at sigma 2-3, to more for louder noise
    bank = 0 if bank_shape is None else BANK_BLOCKS * (bank_shape[0] * bank_shape[1] * 3 + 1024)
    per_frame = int(w * h * 3 * FRAME_SHARE) + INDEX_DTYPE.itemsize
    return 4096 + bank + num_frames * per_frame + END_BYTES


class PackedWriter:
    """Write the frames of one clip into a packed store, one :class:`SensorFrame` at a time.

    The header and the noise bank are written with the first frame (every frame of a clip
    shares its bank); :meth:`release` writes the index and the end record, without which a
    reader refuses the file. Write errors (a full disk) raise
    :class:`~omnibench.errors.OmnibenchError` naming the file.

    Parameters
    ----------
    path : Path
        The store file (created or replaced).
    size : tuple of int
        ``(W, H)`` of the frames.
    keyframe_interval : int
        A keyframe every this many frames.
    level : int
        Zstandard level of the blocks (:data:`~omnibench.clips.packed.codec.LEVEL`, or
        :data:`~omnibench.clips.packed.codec.FIXED_CAMERA_LEVEL` for a fixed camera's frames).
    strip_rows : int or None
        Rows of each independently compressed strip of a frame block (format version 2,
        :data:`~omnibench.clips.packed.layout.STRIP_ROWS`); None writes a version-1 store, one
        Zstandard frame per block (for measurements and compatibility tests).
    """

    def __init__(self, path: Path, size: tuple[int, int], keyframe_interval: int = KEYFRAME_INTERVAL,
                 level: int = codec.LEVEL, strip_rows: int | None = STRIP_ROWS) -> None:
        self.path, self.size, self.count = Path(path), (int(size[0]), int(size[1])), 0
        self.keyframe_interval = int(keyframe_interval)
        self.level = int(level)
        if strip_rows is not None and int(strip_rows) <= 0:
            raise ValueError(f"strip_rows must be positive, got {strip_rows}")
        self._header = StoreHeader(self.size, self.keyframe_interval, None,
                                   None if strip_rows is None else int(strip_rows))
        self._shape = (self.size[1], self.size[0], 3)
        self._rows: list[tuple[int, int, int, int, int]] = []
        self._bank: NoiseBank | None = None
        self._prev: np.ndarray | None = None
        self._text_crc = 0
        self._offset = 0
        self._fh = self._guard(lambda: open(self.path, "wb"))

    def write(self, frame: SensorFrame | np.ndarray) -> None:
        """Append one frame (an ``ndarray`` is a frame of a noise-free sensor)."""
        if not isinstance(frame, SensorFrame):
            frame = SensorFrame(np.asarray(frame))
        clean = np.ascontiguousarray(frame.clean, dtype=np.uint8)
        if clean.shape != self._shape:
            raise OmnibenchError(f"{self.path} frame {self.count}", f"frame has shape {clean.shape}, the store "
                                 f"was opened for {self._shape}")
        if self.count == 0:
            self._start(frame.bank)
        elif frame.bank is not self._bank:
            raise OmnibenchError(f"{self.path} frame {self.count}", "every frame of a store must share one noise bank")
        if frame.bank is not None and not frame.bank.fits(self._shape[:2], frame.offset):
            raise OmnibenchError(f"{self.path} frame {self.count}", f"noise offset {frame.offset} lies outside the bank")
        key = self.count % self.keyframe_interval == 0
        payload = clean if key else np.subtract(clean, self._prev)  # uint8: modulo 256
        if self._header.strip_rows is None:
            self._block(codec.compress(payload, self.level), frame.offset)
        else:
            self._block(codec.compress_strips(payload, self._header.strip_bounds, self.level), frame.offset)
        self._prev = clean
        self.count += 1

    def release(self) -> None:
        """Write the index and the end record and close the file (a store without frames stays unreadable)."""
        if self._fh is None:
            return
        if self.count == 0:
            self._start(None)
        index = np.array(self._rows, dtype=INDEX_DTYPE)
        self._guard(lambda: self._fh.write(encode_end(index, self._offset, self._text_crc)))
        self._guard(self._fh.close)
        self._fh = None

    def _start(self, bank: NoiseBank | None) -> None:
        self._bank = bank
        header = replace(self._header, bank_shape=bank.shape if bank is not None else None).encode()
        self._text_crc = header_text_crc(header)
        self._guard(lambda: self._fh.write(header))
        self._offset = len(header)
        if bank is not None:
            self._block(codec.compress(bank.positive, self.level), (0, 0))
            self._block(codec.compress(bank.negative, self.level), (0, 0))

    def _block(self, blob: bytes, offset: tuple[int, int]) -> None:
        self._guard(lambda: self._fh.write(blob))
        self._rows.append((self._offset, len(blob), zlib.crc32(blob), int(offset[0]), int(offset[1])))
        self._offset += len(blob)

    def _guard(self, call):
        try:
            return call()
        except OSError as exc:
            raise os_error(exc, self.path, "cannot write the frame store", StorageError) from None
