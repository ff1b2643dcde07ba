"""Values as whole-number codes in the sorted order of the values (one factorisation for many groupings).

A sorted ``groupby`` visits its groups in the sorted order of their keys; the bootstrap resamples
units in that order (:mod:`omnibench.evaluation.bootstrap`), so the faster sums of the detection-rate
and lighting cells (``docs/internals.md``, Combining) group by these codes instead and visit the groups
in the same order.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def sorted_codes(values: Any) -> tuple[np.ndarray, tuple[str, ...]]:
    """Each value's index into the sorted distinct values as strings (the order of ``np.unique`` of the strings).

    Parameters
    ----------
    values : array-like or Series
        The values (strings, or what reads as them: each is taken as ``str(value)``).

    Returns
    -------
    codes : ndarray
        int64 index of every value into ``names``.
    names : tuple of str
        The distinct values, sorted.
    """
    import pandas as pd

    codes, uniques = pd.factorize(values, use_na_sentinel=False)
    names = np.asarray([str(u) for u in uniques], dtype=str)
    order = np.argsort(names, kind="stable")
    rank = np.empty(len(order), dtype=np.int64)
    rank[order] = np.arange(len(order))
    return rank[np.asarray(codes, dtype=np.int64)], tuple(names[order].tolist())
