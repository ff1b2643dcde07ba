"""The two-stage bootstrap resample summed draw by draw: the formula every faster path of
``omnibench.evaluation.bootstrap.clustered_sums`` must equal, to the bit."""

from __future__ import annotations

import numpy as np


def reference_sums(columns: np.ndarray, clusters: np.ndarray, resamples: int, rng: np.random.Generator) -> np.ndarray:
    """The two-stage resample summed draw by draw (the formula every path must equal)."""
    values = np.asarray(columns, dtype=float)
    _, code = np.unique(np.asarray(clusters), return_inverse=True)
    code = code.reshape(-1)
    sizes = np.bincount(code)
    parts = np.split(values[np.argsort(code, kind="stable")], np.cumsum(sizes)[:-1])
    drawn = rng.multinomial(len(sizes), np.full(len(sizes), 1.0 / len(sizes)), size=resamples)
    sums = np.zeros((resamples, values.shape[1]))
    for c, n_c in enumerate(sizes.tolist()):
        draws = drawn[:, c] * n_c
        unit = rng.integers(0, n_c, size=int(draws.sum()))
        owner = np.repeat(np.arange(resamples), draws)
        for j in range(values.shape[1]):
            sums[:, j] += np.bincount(owner, weights=parts[c][unit, j], minlength=resamples)
    return sums
