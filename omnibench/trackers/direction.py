"""Choosing among several detections inside a track's search region ([P] Sec. IV-A, ``docs/reconstructions.md#search-region``).

[P] computes the track's moving direction "by following its estimated positions in a
few previous frames" and selects the detection whose direction agrees. Two rules:

* ``paper_direction`` (literal): the candidate with the smallest angle ``δ_i`` between
  ``p_det_i - p_est_{t-1}`` and the heading.
* ``direction_veto`` (harness default, RECON): drop candidates with ``δ_i > θ_max`` and
  take the one nearest to the prediction. The literal rule fails on head-on crossings:
  the other object ahead on the track's own line is also "in the track's direction".

With a single candidate, or an undefined heading (the track moved less than ``v_min``
px/frame over the window: a pedestrian waiting at the kerb), the nearest candidate wins.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from omnibench.trackers.choices import CandidateRule


def heading(history: Sequence[tuple[float, float]], v_min: float) -> tuple[float, float] | None:
    """Sum of the displacements over the stored estimated positions, or None if too slow.

    Parameters
    ----------
    history : sequence of (x, y)
        The last ``k + 1`` estimated positions, oldest first (x unwrapped).
    v_min : float
        Minimum mean speed over the window, px/frame, for the heading to be defined.
    """
    if len(history) < 2:
        return None
    hx = history[-1][0] - history[0][0]
    hy = history[-1][1] - history[0][1]
    if math.hypot(hx, hy) < v_min * (len(history) - 1):
        return None
    return hx, hy


def angles_to_heading(dx: np.ndarray, dy: np.ndarray, head: tuple[float, float]) -> np.ndarray:
    """Angles ``δ_i`` in ``[0, π]`` between displacements ``(dx_i, dy_i)`` and ``head``.

    A zero displacement carries no direction and gets ``δ = 0`` (it never contradicts the heading).
    """
    dot = dx * head[0] + dy * head[1]
    cross = head[0] * dy - head[1] * dx
    return np.abs(np.arctan2(cross, dot))


def choose_candidate(
    rule: CandidateRule,
    distances: np.ndarray,
    deltas: np.ndarray | None,
    theta_max: float,
) -> int | None:
    """Index (into the candidate arrays) of the chosen detection, or None if every one is vetoed.

    Parameters
    ----------
    rule : {"paper_direction", "direction_veto"}
        Selection rule for several candidates.
    distances : ndarray
        Distance of each gated candidate to the prediction ``p_pred``, px.
    deltas : ndarray or None
        Angle of each candidate to the heading (radians); None when the heading is undefined.
    theta_max : float
        Veto angle, radians (``direction_veto`` only).
    """
    if len(distances) == 0:
        return None
    if len(distances) == 1 or deltas is None:
        return int(np.argmin(distances))
    if rule == "paper_direction":
        return int(np.argmin(deltas))
    allowed = deltas <= theta_max
    if not allowed.any():
        return None
    return int(np.argmin(np.where(allowed, distances, np.inf)))
