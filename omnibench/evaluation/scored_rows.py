"""The rows of a record table in the scored frames, sorted, without copying a table that already is.

Filtering a table with a mask and sorting it each copy every column; on a result file of millions of rows
(``omnibench evaluate``, ``docs/metrics.md``) those copies were the peak of memory. :func:`scored_sorted` returns
the same rows in the same order as ``table[in frames].sort_values(keys, kind="stable").reset_index(drop=True)``,
and the table itself (re-indexed without a copy) when every row is scored and the rows are already in order.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import pandas as pd


def scored_sorted(table: pd.DataFrame, frames: tuple[int, int], keys: tuple[str, str]) -> pd.DataFrame:
    """Rows of ``table`` with ``frames[0] <= frame < frames[1]``, stably sorted by the two ``keys``, index 0..n-1.

    Parameters
    ----------
    table : DataFrame
        A record table with a ``frame`` column and the ``keys`` columns.
    frames : tuple of int
        Half-open range of scored frames.
    keys : tuple of str
        Sort keys, the first major (``("frame", "det")``, ``("frame", "track_id")``).
    """
    frame = table["frame"].to_numpy()
    inside = (frame >= frames[0]) & (frame < frames[1])
    if not inside.all():
        table, frame = table[inside], frame[inside]
    major, minor = frame, table[keys[1]].to_numpy()
    if keys[0] != "frame":
        major = table[keys[0]].to_numpy()
    step = np.diff(major)
    ordered = bool(np.all(step >= 0) and np.all(np.diff(minor)[step == 0] >= 0))
    if not ordered:
        table = table.sort_values(list(keys), kind="stable")
    return table.reset_index(drop=True)
