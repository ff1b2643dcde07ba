"""Bulk parsing of MOTChallenge text files (``frame, id, bb_left, bb_top, bb_width, bb_height, ...``).

A MOTChallenge file of a long sequence has millions of rows, so the readers of
:mod:`omnibench.clips.formats.mot` first parse it whole with pandas' C parser and check
whole columns with numpy (:func:`parse_rows`). That fast path accepts only what it can read
exactly as the row-by-row reader does: plain ASCII numbers (digits, sign, point, exponent),
commas and line breaks, the same number of fields on every non-empty line, integer frames and
ids, and every number the readers check finite and within its bound
(:mod:`omnibench.clips.limits`); pandas' parser gives each number the float64 that Python's
``float`` gives its text. Anything else (a space, a letter, an empty field, a ragged
line, a value out of bounds) makes :func:`parse_rows` return None, and the reader then reads
the file line by line, which names the first offending line as ``<file>:<line>``. A file is
therefore accepted or refused, with the same values and the same message, whichever path read it
(``docs/formats.md``, MOTChallenge).
"""

from __future__ import annotations

import io
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from omnibench.clips.limits import MAX_BOX_PX, MAX_FRAME_INDEX

#: Bytes the fast path reads: digits, ``+ - . e E``, commas and line breaks.
_ALLOWED = np.zeros(256, dtype=bool)
_ALLOWED[np.frombuffer(b"0123456789+-.eE,\n\r", dtype=np.uint8)] = True


@dataclass(frozen=True, slots=True)
class MotRows:
    """The rows of a MOTChallenge file, in file order.

    Parameters
    ----------
    fields : int
        Number of fields of every row.
    frame : ndarray of int64
        1-based frame numbers, ``1 .. MAX_FRAME_INDEX + 1``.
    track_id : ndarray of int64
        Ids, ``-1`` (no identity) or ``0 .. 2**63-1``, exact.
    box : ndarray, shape (n, 4)
        ``bb_left, bb_top, bb_width, bb_height`` as float64: finite, sizes non-negative, within ``MAX_BOX_PX``.
    extra : dict of int to ndarray
        The further columns asked for (by 0-based field index), float64 and finite.
    """

    fields: int
    frame: np.ndarray
    track_id: np.ndarray
    box: np.ndarray
    extra: dict[int, np.ndarray]

    def __len__(self) -> int:
        return int(self.frame.size)


#: Integers a float holds exactly.
_EXACT_IN_FLOAT = 2**53
#: Bytes checked at once by :func:`field_count` (its working memory is a few times this).
_CHUNK = 1 << 23


def field_count(data: bytes) -> int | None:
    """The number of fields of every non-empty line, or None when lines differ, or a byte is one the fast path
    does not read (0 for a file without rows). Checked in chunks of whole lines, so memory stays small."""
    if b"\r" in data and data.count(b"\r") != data.count(b"\r\n"):
        return None  # a lone carriage return: a line break for the line reader, left to it
    raw = np.frombuffer(data, dtype=np.uint8)
    fields = 0
    start = 0
    while start < raw.size:
        stop = min(raw.size, start + _CHUNK)
        if stop < raw.size:
            last = data.rfind(b"\n", start, stop)
            stop = last + 1 if last >= start else data.find(b"\n", stop) + 1 or raw.size
        chunk = raw[start:stop]
        if not _ALLOWED[chunk].all():
            return None
        breaks = np.flatnonzero((chunk == 10) | (chunk == 13))
        ends, starts = np.r_[breaks, chunk.size], np.r_[0, breaks + 1]
        filled = ends > starts
        if filled.any():
            commas = np.cumsum(np.r_[0, chunk == 44], dtype=np.int32)
            per_line = commas[ends[filled]] - commas[starts[filled]]
            if not np.all(per_line == per_line[0]) or (fields and per_line[0] + 1 != fields):
                return None
            fields = int(per_line[0]) + 1
        start = stop
    return fields


def parse_rows(path: Path, extra: Callable[[int], tuple[int, ...]] | None = None) -> MotRows | None:
    """Every row of ``path`` parsed and checked in bulk, or None when the line reader must read it (module docstring).

    Parameters
    ----------
    path : Path
        A MOTChallenge text file.
    extra : callable, optional
        The 0-based indices of the further fields to parse, given the number of fields of the rows (each must be
        a finite number on every row).

    A file that is not plain ASCII (not UTF-8 text among them) is left to the line reader, which refuses it.
    """
    import pandas as pd

    data = path.read_bytes()
    fields = field_count(data)
    if fields is None or (fields and fields < 6):
        return None
    wanted = [k for k in (extra(fields) if extra is not None and fields else ()) if k < fields]
    if fields == 0:
        empty = np.empty(0)
        return MotRows(0, empty.astype(np.int64), empty.astype(np.int64), np.empty((0, 4)),
                       {k: empty for k in wanted})
    columns = [0, 1, 2, 3, 4, 5, *wanted]
    dtypes = {0: np.int64, 1: np.int64, **{k: np.float64 for k in columns[2:]}}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # an integer past 64 bits: refused below or by dtype
            table = pd.read_csv(io.BytesIO(data), header=None, usecols=columns, dtype=dtypes, engine="c",
                                skip_blank_lines=True)
    except (ValueError, OverflowError, TypeError, pd.errors.ParserError):
        return None  # a field that is no plain number of its type: the line reader names it
    if any(table[k].dtype != dtypes[k] for k in columns):
        return None
    frame = table[0].to_numpy(np.int64)
    ids = table[1].to_numpy(np.int64)
    box = table[[2, 3, 4, 5]].to_numpy(np.float64)
    values = {k: table[k].to_numpy(np.float64) for k in wanted}
    if frame.size and (frame.min() < 1 or frame.max() > MAX_FRAME_INDEX + 1):
        return None
    if np.any((ids < 0) & (ids != -1)):
        return None
    if ids.size and ids.max() >= _EXACT_IN_FLOAT and any(c in data for c in (b".", b"e", b"E")):
        return None  # pandas reads an integer written as "12.0" or "1.2e1" through a float: exact only below 2**53
    if not (np.isfinite(box).all() and (box[:, 2:] >= 0).all() and (np.abs(box) <= MAX_BOX_PX).all()):
        return None
    if not all(np.isfinite(v).all() for v in values.values()):
        return None
    return MotRows(fields, frame, ids, box, values)
