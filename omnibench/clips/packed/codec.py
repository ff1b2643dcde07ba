"""Block compression of the packed frame store: Zstandard through pyarrow (already a dependency, no new one).

Measured against zlib, LZMA, LZ4 and PNG in ``docs/frames.md``: Zstandard gives the
smallest store among the codecs that decode a 1280x640 frame difference in about a
millisecond, and its output is the same bytes for the same input in every process.
Compression runs with the GIL released, so the store's writer thread overlaps rendering.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

#: Zstandard level of every block. Against the library's default (3), level 6 stores 8-12 % less
#: and decodes the differences of a swaying camera (``wind``) about a third faster, for 5-20 ms
#: more compression per frame on the writer thread (docs/frames.md).
LEVEL = 6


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
