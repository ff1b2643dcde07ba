"""Block compression of the packed frame store: Zstandard through pyarrow (already a dependency, no new one).

Measured against zlib, LZMA, LZ4 and PNG in ``docs/frames.md``: Zstandard decodes a
1280x640 keyframe in about a millisecond and a frame difference in well under one, and
its output is the same bytes for the same input in every process.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

#: Zstandard level of every block (the library's default; higher levels gain little on these frames).
LEVEL = 3


@lru_cache(maxsize=1)
def _codec():
    import pyarrow as pa

    return pa.Codec("zstd", compression_level=LEVEL)


def compress(array: np.ndarray) -> bytes:
    """The compressed bytes of a C-contiguous ``uint8`` array."""
    return _codec().compress(np.ascontiguousarray(array, dtype=np.uint8), asbytes=True)


def decompress(blob: bytes, shape: tuple[int, ...]) -> np.ndarray:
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
