"""Ego-motion of [S2]: LK feature tracks and the 8-parameter bilinear motion model.

``docs/reconstructions.md#s2-ego-motion``–3. Features of ``G_{t-1}`` are tracked into
``G_t`` by pyramidal Lucas–Kanade with a forward–backward check; the bilinear model
``x' = a0 x + a1 y + a2 + a3 x y``, ``y' = a4 x + a5 y + a6 + a7 x y`` is fitted by
least squares and refitted on its inliers until the inlier set stops changing
([S2]; RECON: inlier radius 1 px, at most 10 rounds).
"""

from __future__ import annotations

import cv2
import numpy as np

#: The identity bilinear model ``(a0 .. a3, a4 .. a7)``.
IDENTITY = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0])
_LK_PARAMS = {"winSize": (15, 15), "maxLevel": 2,
              "criteria": (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 10, 0.03)}
_MIN_PAIRS = 8


def apply_bilinear(model: np.ndarray, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Evaluate the bilinear model at ``(x, y)`` (arrays of any equal shape)."""
    a = model
    return a[0] * x + a[1] * y + a[2] + a[3] * x * y, a[4] * x + a[5] * y + a[6] + a[7] * x * y


def fit_bilinear(source: np.ndarray, target: np.ndarray, inlier_px: float = 1.0,
                 max_rounds: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares bilinear model mapping ``source`` points (N x 2) onto ``target`` points.

    Returns the model and the boolean inlier mask of the last round. With fewer than
    8 pairs (or a degenerate set), the identity.
    """
    inliers = np.ones(len(source), dtype=bool)
    if len(source) < _MIN_PAIRS:
        return IDENTITY.copy(), inliers
    model = IDENTITY.copy()
    for _ in range(max_rounds):
        x, y = source[inliers, 0], source[inliers, 1]
        design = np.stack([x, y, np.ones_like(x), x * y], axis=1)
        coef_x, *_ = np.linalg.lstsq(design, target[inliers, 0], rcond=None)
        coef_y, *_ = np.linalg.lstsq(design, target[inliers, 1], rcond=None)
        model = np.concatenate([coef_x, coef_y])
        px, py = apply_bilinear(model, source[:, 0], source[:, 1])
        updated = np.hypot(px - target[:, 0], py - target[:, 1]) < inlier_px
        if updated.sum() < _MIN_PAIRS or np.array_equal(updated, inliers):
            break
        inliers = updated
    return model, inliers


def track_features(previous: np.ndarray, current: np.ndarray, max_corners: int = 500,
                   quality_level: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """Matched points ``(p_previous, p_current)`` (N x 2 each) passing the forward–backward check.

    ``goodFeaturesToTrack`` (min distance 7, block 7) on the previous frame, LK into the
    current frame and back; pairs whose round trip misses by 1 px or more are dropped.
    """
    corners = cv2.goodFeaturesToTrack(previous, maxCorners=max_corners, qualityLevel=quality_level,
                                      minDistance=7, blockSize=7)
    if corners is None:
        empty = np.zeros((0, 2), np.float32)
        return empty, empty
    forward, status, _ = cv2.calcOpticalFlowPyrLK(previous, current, corners, None, **_LK_PARAMS)
    backward, status_back, _ = cv2.calcOpticalFlowPyrLK(current, previous, forward, None, **_LK_PARAMS)
    round_trip = np.abs(corners - backward).reshape(-1, 2).max(axis=1)
    good = (round_trip < 1.0) & (status.ravel() == 1) & (status_back.ravel() == 1)
    return corners.reshape(-1, 2)[good], forward.reshape(-1, 2)[good]
