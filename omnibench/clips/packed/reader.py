"""Read a packed frame store: the frames the renderer produced, byte for byte, sequentially or frame by frame.

A frame is decoded from its keyframe and the differences after it, then the clip's
sensor noise is added from the stored bank at the stored offset (:mod:`.noise`), so
reading depends on no random-number generator and on no read order (``docs/frames.md``).
A caller that reads a few rows of each frame (the report's failure-case crops) names them to
:meth:`PackedReader.frames_at`, which then decodes only the strips of a version-2 store that
hold them.
"""

from __future__ import annotations

import zlib
from collections.abc import Collection, Iterable, Iterator, Mapping
from pathlib import Path
from typing import BinaryIO

import numpy as np

from omnibench.clips.packed import codec
from omnibench.clips.packed.layout import StoreLayout, read_layout
from omnibench.clips.packed.noise import NoiseBank
from omnibench.errors import OmnibenchError

#: Strips of a frame block, by position (top strip 0), ascending.
Strips = tuple[int, ...]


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
        self._bounds = header.strip_bounds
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

    def frames_at(self, indices: Iterable[int],
                  rows: Mapping[int, Collection[int] | np.ndarray] | None = None) -> Iterator[tuple[int, np.ndarray]]:
        """``(i, frame i)`` of the frames ``indices`` in ascending order, each keyframe run decoded once.

        The blocks of a keyframe interval are decoded from its keyframe up to the last frame wanted in it and no
        further, and the sensor noise is added to the wanted frames only: the same frames as :meth:`frame` and
        iteration give, for at most as many blocks as reading the store in a row up to the last of them.
        Indices outside the store are not yielded.

        Parameters
        ----------
        indices : iterable of int
            The frames wanted.
        rows : mapping of int to rows, optional
            For a frame index, the rows of the frame the caller will read (a frame not in it is read whole).
            Each block of a keyframe run is then decoded only in the strips (``docs/frames.md``, Store layout)
            that hold rows of the wanted frames at or after it, and the noise is added to those strips alone:
            frame ``i`` has exactly the bytes of the whole frame in every strip that holds one of
            ``rows[i]``, and zeros in the other strips. A version-1 store's frame is one strip.
        """
        wanted = sorted({int(i) for i in indices if 0 <= int(i) < len(self)})
        if not wanted:
            return
        if rows is not None:
            yield from self._parts_at(wanted, rows)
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

    def _parts_at(self, wanted: list[int],
                  rows: Mapping[int, Collection[int] | np.ndarray]) -> Iterator[tuple[int, np.ndarray]]:
        """:meth:`frames_at` with ``rows``: each block decoded in the strips of the wanted frames at or after it."""
        k = self.keyframe_interval
        strips = {i: self._strips_of(rows[i]) if i in rows else self._all for i in wanted}
        runs: dict[int, list[int]] = {}
        for i in wanted:
            runs.setdefault(i - i % k, []).append(i)
        with self._open() as fh:
            for start, frames in runs.items():
                # needed[j]: the strips of frames[j:], which the blocks after frames[j - 1] up to frames[j] feed
                needed: list[Strips] = []
                union: set[int] = set()
                for i in reversed(frames):
                    union.update(strips[i])
                    needed.append(tuple(sorted(union)))
                needed.reverse()
                clean: np.ndarray | None = None
                at = start - 1
                for i, need in zip(frames, needed, strict=True):
                    while at < i:
                        at += 1
                        clean = self._clean(fh, at, clean, need)
                    assert clean is not None
                    yield i, self._finish_strips(clean, i, strips[i])

    @property
    def _all(self) -> Strips:
        return tuple(range(len(self._bounds)))

    def _strips_of(self, rows: Collection[int] | np.ndarray) -> Strips:
        """The strips that hold ``rows`` (rows outside the frame are left out)."""
        r = np.asarray(rows, dtype=np.int64).ravel()
        r = r[(r >= 0) & (r < self._shape[0])]
        if self.layout.header.strip_rows is None:
            return (0,) if r.size else ()
        return tuple(int(s) for s in np.unique(r // self.layout.header.strip_rows))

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

    def _clean(self, fh: BinaryIO, i: int, previous: np.ndarray | None, strips: Strips | None = None) -> np.ndarray:
        """Noise-free frame ``i`` from its block and, for a difference block, frame ``i - 1``.

        With ``strips`` (a version-2 store), only those strips are decoded: the other rows of the result are
        undefined (stale or uninitialised) and must not be read.
        """
        where = f"{self.path} frame {i + 1}"
        key = i % self.keyframe_interval == 0
        blob = memoryview(self._read_blob(fh, self._first + i, where))
        if self.layout.header.strip_rows is None:
            spans = [(0, len(blob))]  # version 1: one strip
        else:
            try:
                spans = codec.strip_spans(blob, len(self._bounds))
            except ValueError as exc:
                raise OmnibenchError(where, f"damaged frame store: the block does not decompress ({exc})") from None
        count = len(spans)
        runs = [(0, count)] if strips is None or len(strips) == count else _runs(strips)
        if runs == [(0, count)]:
            # the whole frame: its strips are consecutive Zstandard frames, which one call decodes in a row
            block = self._decompress(blob[spans[0][0]:], where, self._shape)
            if key:
                return block
            assert previous is not None  # a difference block follows the frame before it
            # uint8: modulo 256, undoes the writer's difference; into ``previous`` when it is a sum made here (never
            # seen outside: callers receive copies or the last of the run), else into a new array
            return np.add(previous, block, out=previous if previous.flags.writeable else None)
        if key:
            out = np.empty(self._shape, np.uint8)
        else:
            assert previous is not None  # a difference block follows the frame before it
            out = previous if previous.flags.writeable else np.array(previous)
        width = self._shape[1]
        for s0, s1 in runs:  # strips s0 .. s1 - 1, decoded in one call
            first, end = self._bounds[s0][0], self._bounds[s1 - 1][1]
            part = self._decompress(blob[spans[s0][0]:spans[s1 - 1][1]], where, (end - first, width, 3))
            if key:
                out[first:end] = part
            else:
                np.add(out[first:end], part, out=out[first:end])  # uint8: modulo 256
        return out

    def _finish(self, clean: np.ndarray, i: int) -> np.ndarray:
        bank = self._noise_bank()
        if bank is None:
            return np.array(clean)
        row = self.layout.index[self._first + i]
        return bank.add_to(clean, (int(row["dy"]), int(row["dx"])))

    def _finish_strips(self, clean: np.ndarray, i: int, strips: Strips) -> np.ndarray:
        """Frame ``i`` in ``strips`` (noise added there alone), zeros elsewhere."""
        if strips == self._all:
            return self._finish(clean, i)
        bank = self._noise_bank()
        row = self.layout.index[self._first + i]
        dy, dx = int(row["dy"]), int(row["dx"])
        out = np.zeros(self._shape, np.uint8)
        for s0, s1 in _runs(strips):
            first, end = self._bounds[s0][0], self._bounds[s1 - 1][1]
            if bank is None:
                out[first:end] = clean[first:end]
            else:
                bank.add_to(clean[first:end], (dy + first, dx), out=out[first:end])
        return out

    def _noise_bank(self) -> NoiseBank | None:
        shape = self.layout.header.bank_shape
        if shape is None or self._bank is not None:
            return self._bank
        with self._open() as fh:
            planes = [self._read_block(fh, k, f"{self.path} noise bank", (*shape, 3)) for k in (0, 1)]
        self._bank = NoiseBank(*planes)
        return self._bank

    def _read_block(self, fh: BinaryIO, k: int, where: str, shape: tuple[int, ...]) -> np.ndarray:
        return self._decompress(self._read_blob(fh, k, where), where, shape)

    def _read_blob(self, fh: BinaryIO, k: int, where: str) -> bytes:
        """The compressed bytes of block ``k``, checked against the index's CRC-32."""
        row = self.layout.index[k]
        try:
            fh.seek(int(row["offset"]))
            blob = fh.read(int(row["length"]))
        except OSError as exc:
            raise OmnibenchError(where, f"cannot read the frame store: {exc.strerror or exc}") from None
        if len(blob) != int(row["length"]) or zlib.crc32(blob) != int(row["crc"]):
            raise OmnibenchError(where, "damaged frame store: the block fails its checksum")
        return blob

    @staticmethod
    def _decompress(blob: bytes | memoryview, where: str, shape: tuple[int, ...]) -> np.ndarray:
        try:
            return codec.decompress(blob, shape)
        except ValueError as exc:
            raise OmnibenchError(where, f"damaged frame store: the block does not decompress ({exc})") from None


def _runs(strips: Strips) -> list[tuple[int, int]]:
    """Ascending strip numbers as maximal runs ``(first, end)`` of consecutive ones."""
    runs: list[tuple[int, int]] = []
    for k in strips:
        if runs and runs[-1][1] == k:
            runs[-1] = (runs[-1][0], k + 1)
        else:
            runs.append((k, k + 1))
    return runs
