"""Read a packed frame store: the frames the renderer produced, byte for byte, sequentially or frame by frame.

A frame is decoded from its keyframe and the differences after it, then the clip's
sensor noise is added from the stored bank at the stored offset (:mod:`.noise`), so
reading depends on no random-number generator and on no read order (``docs/frames.md``).
"""

from __future__ import annotations

import zlib
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import BinaryIO

import numpy as np

from omnibench.clips.packed import codec
from omnibench.clips.packed.layout import StoreLayout, read_layout
from omnibench.clips.packed.noise import NoiseBank
from omnibench.errors import OmnibenchError


class PackedReader:
    """The frames of a packed store (``frames.obf``).

    The header, index and end record are checked on opening; each block's checksum when it
    is read. Every frame returned is a fresh, writable ``uint8`` BGR array.

    Parameters
    ----------
    path : str or Path
        The store file.

    Raises
    ------
    OmnibenchError
        When the file is missing, not a store, or damaged (one line naming the file; a
        block that fails its checksum or does not decompress names the frame too).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.layout: StoreLayout = read_layout(self.path)
        header = self.layout.header
        self.size = header.size
        self.keyframe_interval = header.keyframe_interval
        self._shape = header.frame_shape
        self._first = header.bank_blocks
        self._bank: NoiseBank | None = None

    def __len__(self) -> int:
        return self.layout.num_frames

    def __iter__(self) -> Iterator[np.ndarray]:
        """Frames from frame 0, each decoded once."""
        with self._open() as fh:
            clean = None
            for i in range(len(self)):
                clean = self._clean(fh, i, clean)
                yield self._finish(clean, i)

    def frame(self, i: int) -> np.ndarray:
        """Frame ``i`` alone (decodes at most ``keyframe_interval`` blocks)."""
        return self._finish(self.clean(i), i)

    def frames_at(self, indices: Iterable[int]) -> Iterator[tuple[int, np.ndarray]]:
        """``(i, frame i)`` of the frames ``indices`` in ascending order, each keyframe run decoded once.

        The blocks of a keyframe interval are decoded from its keyframe up to the last frame wanted in it and no
        further, and the sensor noise is added to the wanted frames only: the same frames as :meth:`frame` and
        iteration give, for at most as many blocks as reading the store in a row up to the last of them.
        Indices outside the store are not yielded.
        """
        wanted = sorted({int(i) for i in indices if 0 <= int(i) < len(self)})
        if not wanted:
            return
        k = self.keyframe_interval
        with self._open() as fh:
            clean: np.ndarray | None = None
            at = -1  # the frame ``clean`` holds
            for i in wanted:
                start = i - i % k
                if at < start:
                    at, clean = start - 1, None
                while at < i:
                    at += 1
                    clean = self._clean(fh, at, clean)
                assert clean is not None
                yield i, self._finish(clean, i)

    def clean(self, i: int) -> np.ndarray:
        """The noise-free frame ``i`` (read-only)."""
        if not 0 <= i < len(self):
            raise IndexError(f"frame {i} of a store of {len(self)} frames")
        with self._open() as fh:
            clean = None
            for k in range(i - i % self.keyframe_interval, i + 1):
                clean = self._clean(fh, k, clean)
            return clean

    def _open(self) -> BinaryIO:
        try:
            return open(self.path, "rb")
        except OSError as exc:
            raise OmnibenchError(str(self.path), f"cannot read the frame store: {exc.strerror or exc}") from None

    def _clean(self, fh: BinaryIO, i: int, previous: np.ndarray | None) -> np.ndarray:
        """Noise-free frame ``i`` from its block and, for a difference block, frame ``i - 1``."""
        block = self._read_block(fh, self._first + i, f"{self.path} frame {i + 1}")
        if i % self.keyframe_interval == 0:
            return block
        # uint8: modulo 256, undoes the writer's difference; into ``previous`` when it is a sum made here (never
        # seen outside: callers receive copies or the last of the run), else into a new array
        return np.add(previous, block, out=previous if previous is not None and previous.flags.writeable else None)

    def _finish(self, clean: np.ndarray, i: int) -> np.ndarray:
        bank = self._noise_bank()
        if bank is None:
            return np.array(clean)
        row = self.layout.index[self._first + i]
        return bank.add_to(clean, (int(row["dy"]), int(row["dx"])))

    def _noise_bank(self) -> NoiseBank | None:
        shape = self.layout.header.bank_shape
        if shape is None or self._bank is not None:
            return self._bank
        with self._open() as fh:
            planes = [self._read_block(fh, k, f"{self.path} noise bank", (*shape, 3)) for k in (0, 1)]
        self._bank = NoiseBank(*planes)
        return self._bank

    def _read_block(self, fh: BinaryIO, k: int, where: str, shape: tuple[int, ...] | None = None) -> np.ndarray:
        row = self.layout.index[k]
        try:
            fh.seek(int(row["offset"]))
            blob = fh.read(int(row["length"]))
        except OSError as exc:
            raise OmnibenchError(where, f"cannot read the frame store: {exc.strerror or exc}") from None
        if len(blob) != int(row["length"]) or zlib.crc32(blob) != int(row["crc"]):
            raise OmnibenchError(where, "damaged frame store: the block fails its checksum")
        try:
            return codec.decompress(blob, shape or self._shape)
        except ValueError as exc:
            raise OmnibenchError(where, f"damaged frame store: the block does not decompress ({exc})") from None
