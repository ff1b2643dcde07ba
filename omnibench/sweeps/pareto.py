"""Pareto fronts of a method's sweep points: maximise the detection rate, minimise a cost (``docs/sweeps.md``).

A point is *dominated* when another point of the same method has a cost at most its cost and
a detection rate at least its rate, one of the two strictly. The front is every point that is
not dominated; points with an undefined coordinate (NaN) are on no front. Two points with the
same cost keep only the higher rate; two identical points (same cost, same rate) dominate
neither and are both on the front. The costs are the FP rate (the axes of [P] Table 1 and
Fig. 19 together) and the mean ms per frame.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

#: The fronts a sweep table carries: (name, cost column, rate column); its column ``front_<name>``.
FRONTS = (("fp", "fp_rate", "dr"), ("ms", "ms_per_frame", "dr"))


def pareto_mask(cost: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """True for the points no other point dominates (lower or equal cost, higher or equal rate, one strictly).

    Parameters
    ----------
    cost : array of float
        The coordinate to minimise.
    rate : array of float
        The coordinate to maximise.

    Returns
    -------
    array of bool
        The front; False wherever ``cost`` or ``rate`` is NaN.
    """
    cost = np.asarray(cost, dtype=float)
    rate = np.asarray(rate, dtype=float)
    valid = np.isfinite(cost) & np.isfinite(rate)
    c, r = cost[valid], rate[valid]
    no_worse = (c[None, :] <= c[:, None]) & (r[None, :] >= r[:, None])  # [i, j]: j is no worse than i
    better = (c[None, :] < c[:, None]) | (r[None, :] > r[:, None])
    dominated = (no_worse & better).any(axis=1)
    out = np.zeros(len(cost), dtype=bool)
    out[np.flatnonzero(valid)[~dominated]] = True
    return out


def with_fronts(table: pd.DataFrame) -> pd.DataFrame:
    """The sweep table with one boolean column ``front_<name>`` per entry of :data:`FRONTS`, per method."""
    out = table.copy()
    for name, cost, rate in FRONTS:
        column = np.zeros(len(out), dtype=bool)
        for idx in out.groupby("method", sort=False).indices.values():
            column[idx] = pareto_mask(out[cost].to_numpy(float)[idx], out[rate].to_numpy(float)[idx])
        out[f"front_{name}"] = column
    return out


def front(table: pd.DataFrame, method: str, name: str = "fp") -> pd.DataFrame:
    """The rows of one method on the front ``name`` (of :data:`FRONTS`), by increasing cost, then rate."""
    cost, rate = {n: (c, r) for n, c, r in FRONTS}[name]
    part = table[table["method"] == method]
    on = pareto_mask(part[cost].to_numpy(float), part[rate].to_numpy(float))
    return part[on].sort_values([cost, rate], kind="stable")
