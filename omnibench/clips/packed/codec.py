"""Block compression of the packed frame store: Zstandard through pyarrow (already a dependency, no new one).

Measured against zlib, LZMA, LZ4 and PNG in ``docs/frames.md``: Zstandard gives the
smallest store among the codecs that decode a 1280x640 frame difference in about a
millisecond, and its output is the same bytes for the same input in every process.
Compression runs with the GIL released, so the store's writer thread overlaps rendering.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from functools import lru_cache

import numpy as np

#: Rows ``(first, end)`` of one strip of a frame.
Strip = tuple[int, int]

#: Zstandard level of the blocks of a swaying camera's clip. Against the library's default (3), level 6
#: stores 8-12 % less and decodes the differences of a swaying camera (``wind``) faster (0.1-1.7 ms of
#: 3-4 ms), for 5-20 ms more compression per frame on the writer thread (docs/frames.md).
LEVEL = 6
#: Zstandard level of the blocks of a fixed camera's clip: its frame differences decode as fast at
#: level 3 as at 6 (within the rounds), store 7-14 % more, and compress in 1.6-3.1 ms instead of
#: 7-15 ms per 1280x640 frame (docs/frames.md). Any level decodes with the same decoder.
FIXED_CAMERA_LEVEL = 3


@lru_cache(maxsize=4)
def _codec(level: int = LEVEL):
    import pyarrow as pa

    return pa.Codec("zstd", compression_level=level)


def compress(array: np.ndarray, level: int = LEVEL) -> bytes:
    """The compressed bytes of a C-contiguous ``uint8`` array at Zstandard ``level``."""
    return _codec(level).compress(np.ascontiguousarray(array, dtype=np.uint8), asbytes=True)


def decompress(blob: bytes | memoryview, shape: tuple[int, ...]) -> np.ndarray:
    """The read-only ``uint8`` array of ``shape`` that ``blob`` holds.

    Raises
    ------
    ValueError
        When ``blob`` is not a Zstandard frame of exactly that many bytes.
    """
    import pyarrow as pa

    nbytes = int(np.prod(shape))
    try:
        buf = _codec().decompress(blob, decompressed_size=nbytes)
    except (pa.ArrowException, OSError) as exc:
        raise ValueError(str(exc).splitlines()[0] if str(exc) else type(exc).__name__) from None
    if buf.size != nbytes:
        raise ValueError(f"holds {buf.size} bytes, expected {nbytes}")
    return np.frombuffer(buf, np.uint8).reshape(shape)


def compress_strips(frame: np.ndarray, strips: Sequence[Strip], level: int = LEVEL) -> bytes:
    """A strip block of ``frame``: the compressed lengths of its ``strips`` (``uint32`` each), then each strip
    ``frame[first:end]`` as its own Zstandard frame at ``level``, in order (``docs/frames.md``, Store layout)."""
    parts = [compress(frame[first:end], level) for first, end in strips]
    return struct.pack(f"<{len(parts)}I", *(len(p) for p in parts)) + b"".join(parts)


def strip_spans(blob: bytes | memoryview, count: int) -> list[tuple[int, int]]:
    """``(start, end)`` in ``blob`` of each of the ``count`` compressed strips of a strip block.

    Raises
    ------
    ValueError
        When the table of lengths does not fit ``blob`` or its lengths do not add up to the rest of it.
    """
    table = 4 * count
    if len(blob) < table:
        raise ValueError(f"the block is shorter than its table of {count} strips")
    lengths = struct.unpack_from(f"<{count}I", blob)
    if table + sum(lengths) != len(blob):
        raise ValueError(f"its {count} strips' lengths do not add up to the block")
    spans, at = [], table
    for n in lengths:
        spans.append((at, at + n))
        at += n
    return spans
