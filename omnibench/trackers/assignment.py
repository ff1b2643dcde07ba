"""One-to-one assignment of tracks to detections on a gated cost matrix (``assignment: global``, ``docs/reconstructions.md#search-region``).

Pairs outside the gate carry an infinite cost and are never assigned. The Hungarian
solver (:func:`scipy.optimize.linear_sum_assignment`) needs finite entries, so forbidden
pairs get a cost larger than any sum of allowed ones and are dropped afterwards; the
assignment among allowed pairs is then the minimum-cost one with the most pairs.
"""

from __future__ import annotations

import numpy as np


def assign(cost: np.ndarray) -> list[tuple[int, int]]:
    """Minimum-cost one-to-one pairs ``(row, column)`` with finite cost, sorted by row.

    Parameters
    ----------
    cost : ndarray
        ``tracks x detections`` costs; ``inf`` (or NaN) marks a forbidden pair.
    """
    from scipy.optimize import linear_sum_assignment

    cost = np.asarray(cost, dtype=float)
    if cost.size == 0:
        return []
    allowed = np.isfinite(cost)
    if not allowed.any():
        return []
    finite = cost[allowed]
    # Larger than any total of allowed costs: a forbidden pair is never traded for allowed ones.
    forbidden = (np.abs(finite).sum() + 1.0) * (min(cost.shape) + 1)
    rows, cols = linear_sum_assignment(np.where(allowed, cost, forbidden))
    return [(int(r), int(c)) for r, c in zip(rows, cols, strict=True) if allowed[r, c]]
