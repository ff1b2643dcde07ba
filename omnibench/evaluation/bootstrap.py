"""Bootstrap confidence intervals of a ratio over independent units (objects).

Frames of one object are strongly correlated (an object missed at 30 m is likely missed
in the next frame too), so intervals resample *objects* with replacement, each carrying
its own hit and total counts, and take the percentile interval of the pooled ratio
``sum(hits) / sum(totals)`` (issue 8; Efron & Tibshirani's percentile bootstrap).
Seeds are derived from the settings' seed and the cell's name, so results do not depend
on evaluation order.
"""

from __future__ import annotations

import math
import zlib

import numpy as np

#: Largest number of resample x unit entries drawn at once (memory bound).
_CHUNK = 4_000_000


def cell_rng(seed: int, key: str) -> np.random.Generator:
    """Generator seeded by ``seed`` and a stable hash of the cell name ``key``."""
    return np.random.default_rng([int(seed) & 0xFFFFFFFF, zlib.crc32(key.encode("utf-8"))])


def ratio_interval(hits: np.ndarray, totals: np.ndarray, *, resamples: int, confidence: float,
                   rng: np.random.Generator) -> tuple[float, float]:
    """Percentile bootstrap interval of ``sum(hits) / sum(totals)`` resampling units.

    Parameters
    ----------
    hits, totals : ndarray
        Per-unit counts (``hits <= totals``).
    resamples : int
        Bootstrap resamples; 0 gives ``(nan, nan)``.
    confidence : float
        Confidence level, e.g. 0.95.
    rng : Generator
        Random source (see :func:`cell_rng`).

    Returns
    -------
    tuple of float
        ``(low, high)``; ``(nan, nan)`` without units or resamples.
    """
    hits = np.asarray(hits, dtype=float)
    totals = np.asarray(totals, dtype=float)
    n = len(hits)
    if n == 0 or resamples <= 0 or totals.sum() == 0:
        return math.nan, math.nan
    per_chunk = max(1, _CHUNK // n)
    ratios = []
    done = 0
    while done < resamples:
        b = min(per_chunk, resamples - done)
        idx = rng.integers(0, n, size=(b, n))
        num = hits[idx].sum(axis=1)
        den = totals[idx].sum(axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            ratios.append(np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan))
        done += b
    r = np.concatenate(ratios)
    alpha = (1.0 - confidence) / 2.0
    low, high = np.nanquantile(r, [alpha, 1.0 - alpha])
    return float(low), float(high)
