"""How a method's headline metrics move with one swept parameter (``docs/sweeps.md``, the sensitivity figures).

With one swept parameter each point is one value. With several (a grid), the other parameters
are *marginalised*: each value of the parameter gets the mean of the metric over the method's
points that hold it, every point weighing the same (RECON: the mean over the grid, not the best
point, so that a figure does not depend on how "best" is chosen; ``n_points`` says how many
points each value averages).
"""

from __future__ import annotations

import pandas as pd

from omnibench.sweeps.table import PARAM_PREFIX, param_columns

#: Metrics a sensitivity table averages.
SENSITIVITY_METRICS = ("dr", "fp_rate", "ms_per_frame")
#: Columns of :func:`sensitivity`.
SENSITIVITY_COLUMNS = ("method", "param", "value", "n_points", *SENSITIVITY_METRICS)


def swept_parameters(table: pd.DataFrame) -> list[str]:
    """The swept parameter names of a sweep table (without the ``param.`` prefix)."""
    return [c[len(PARAM_PREFIX):] for c in param_columns(table)]


def sensitivity(table: pd.DataFrame, param: str) -> pd.DataFrame:
    """Per method sweeping ``param`` and per value of it: the mean of each metric over the points holding it.

    Returns
    -------
    DataFrame
        Columns :data:`SENSITIVITY_COLUMNS`, methods in table order, values increasing (text
        values in text order).
    """
    column = PARAM_PREFIX + param
    rows = []
    for method in dict.fromkeys(table["method"]):
        part = table[(table["method"] == method) & table[column].notna()]
        if part.empty:
            continue
        grouped = part.groupby(column, sort=True)
        means = grouped[list(SENSITIVITY_METRICS)].mean()
        counts = grouped.size()
        for value, row in means.iterrows():
            rows.append({"method": method, "param": param, "value": value, "n_points": int(counts[value]),
                         **{k: float(row[k]) for k in SENSITIVITY_METRICS}})
    return pd.DataFrame(rows, columns=list(SENSITIVITY_COLUMNS))
