"""Per-frame one-to-one matching of predictions to ground truth (spec ``algorithms.md`` §7.1).

Three rules (``EvaluationSettings.matching``):

* ``centre_in_box``: the prediction's centre lies inside the ground-truth box (lenient,
  suits tiny far objects); among valid pairs the closest centres are preferred;
* ``centre_distance``: centre distance ``<= tau`` pixels, ``tau`` the configured
  threshold or ``max(5, 0.5 * GT diagonal)``;
* ``iou``: IoU ``>= iou_threshold``; among valid pairs the highest IoU is preferred.

Pairs are assigned one-to-one with ``scipy.optimize.linear_sum_assignment`` (the number
of valid matches is maximised first, then the total cost minimised). On periodic (ERP)
images the prediction is shifted by a multiple of the width to the copy closest to the
ground truth before any comparison (register item 16, RECON).

Ignored ground truth (``GroundTruthObject.ignore``) is handled as MOTChallenge does:
predictions are matched against all ground truth, predictions matched to an ignored
object are removed (neither true nor false positives), and the ignored objects are
removed; in addition a prediction whose centre lies inside an ignored box (an ignore
region) is removed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from omnibench.camera.seam import wrapped_dx_array

#: Cost given to invalid pairs: larger than any sum of valid costs in one frame.
_INVALID = 1e12
_EPS = np.finfo(float).eps


@dataclass(frozen=True, slots=True)
class MatchRule:
    """A matching rule with its thresholds (from ``EvaluationSettings``).

    Parameters
    ----------
    name : {"centre_in_box", "centre_distance", "iou"}
        Rule.
    iou_threshold : float
        Minimum IoU for ``iou``.
    distance_threshold_px : float or None
        Maximum centre distance for ``centre_distance``; None = ``max(5, 0.5 * GT diagonal)``.
    """

    name: str
    iou_threshold: float = 0.5
    distance_threshold_px: float | None = None


@dataclass(frozen=True, slots=True)
class PairScores:
    """Pairwise scores of ``n`` ground-truth boxes (rows) and ``m`` predictions (columns).

    Parameters
    ----------
    valid : ndarray of bool
        Pairs allowed by the rule.
    cost : ndarray of float
        Assignment cost of each pair (lower is better; meaningful where valid).
    distance_px : ndarray of float
        Centre distance, seam-aware, pixels.
    iou : ndarray of float
        Seam-aware IoU (0 where a prediction has no box).
    """

    valid: np.ndarray
    cost: np.ndarray
    distance_px: np.ndarray
    iou: np.ndarray


def pair_scores(gt_boxes: np.ndarray, pred_boxes: np.ndarray, pred_points: np.ndarray, rule: MatchRule,
                width: float | None) -> PairScores:
    """Score every ground-truth box against every prediction.

    Parameters
    ----------
    gt_boxes : ndarray, shape (n, 4)
        Ground-truth ``(x, y, w, h)`` in the prediction's image.
    pred_boxes : ndarray, shape (m, 4)
        Predicted boxes (rows of NaN when a prediction has no box).
    pred_points : ndarray, shape (m, 2)
        Predicted positions (``p_det`` or ``p_est``), used by the centre rules.
    rule : MatchRule
        Matching rule.
    width : float or None
        Image width when x is periodic, else None.
    """
    g = np.asarray(gt_boxes, dtype=float).reshape(-1, 4)[:, None, :]
    p = np.asarray(pred_boxes, dtype=float).reshape(-1, 4)[None, :, :]
    pts = np.asarray(pred_points, dtype=float).reshape(-1, 2)[None, :, :]
    gcx, gcy = g[..., 0] + g[..., 2] / 2.0, g[..., 1] + g[..., 3] / 2.0
    dx = wrapped_dx_array(pts[..., 0], gcx, width)
    dy = pts[..., 1] - gcy
    distance = np.hypot(dx, dy)
    iou = _iou(g, p, width)
    if rule.name == "centre_in_box":
        valid = (np.abs(dx) <= g[..., 2] / 2.0) & (np.abs(dy) <= g[..., 3] / 2.0)
        cost = distance
    elif rule.name == "centre_distance":
        tau = (np.full(g.shape[:1] + (1,), rule.distance_threshold_px) if rule.distance_threshold_px is not None
               else np.maximum(5.0, 0.5 * np.hypot(g[..., 2], g[..., 3])))
        valid = distance <= tau
        cost = distance
    elif rule.name == "iou":
        valid = iou >= rule.iou_threshold - _EPS
        cost = 1.0 - iou
    else:
        raise ValueError(f"unknown matching rule {rule.name!r}")
    valid = valid & np.isfinite(cost)
    return PairScores(valid, cost, distance, iou)


def _iou(g: np.ndarray, p: np.ndarray, width: float | None) -> np.ndarray:
    """Seam-aware IoU of broadcast ``(n, 1, 4)`` and ``(1, m, 4)`` boxes (0 for NaN boxes)."""
    gcx = g[..., 0] + g[..., 2] / 2.0
    pcx = p[..., 0] + p[..., 2] / 2.0
    px = gcx + wrapped_dx_array(pcx, gcx, width) - p[..., 2] / 2.0
    ix = np.minimum(g[..., 0] + g[..., 2], px + p[..., 2]) - np.maximum(g[..., 0], px)
    iy = np.minimum(g[..., 1] + g[..., 3], p[..., 1] + p[..., 3]) - np.maximum(g[..., 1], p[..., 1])
    inter = np.clip(ix, 0.0, None) * np.clip(iy, 0.0, None)
    union = g[..., 2] * g[..., 3] + p[..., 2] * p[..., 3] - inter
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(union > 0, inter / union, 0.0)
    return np.nan_to_num(out, nan=0.0)


def assign(scores: PairScores) -> tuple[np.ndarray, np.ndarray]:
    """One-to-one assignment among valid pairs: ``(gt_rows, pred_cols)``."""
    n, m = scores.valid.shape
    if n == 0 or m == 0 or not scores.valid.any():
        return np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp)
    cost = np.where(scores.valid, scores.cost, _INVALID)
    rows, cols = linear_sum_assignment(cost)
    keep = scores.valid[rows, cols]
    return rows[keep], cols[keep]


@dataclass(frozen=True, slots=True)
class FrameMatch:
    """The result of matching one frame.

    Parameters
    ----------
    gt_rows, pred_cols : ndarray of int
        Matched pairs (indices into the frame's ground truth and predictions); only
        non-ignored ground truth appears.
    removed : ndarray of bool, shape (m,)
        Predictions removed by an ignored object or ignore region.
    scores : PairScores
        The pairwise scores the assignment used.
    """

    gt_rows: np.ndarray
    pred_cols: np.ndarray
    removed: np.ndarray
    scores: PairScores


def match_frame(gt_boxes: np.ndarray, gt_ignore: np.ndarray, pred_boxes: np.ndarray, pred_points: np.ndarray,
                rule: MatchRule, width: float | None) -> FrameMatch:
    """Match one frame, handling ignored ground truth as MOTChallenge does (module docstring)."""
    scores = pair_scores(gt_boxes, pred_boxes, pred_points, rule, width)
    rows, cols = assign(scores)
    ignore = np.asarray(gt_ignore, dtype=bool)
    m = scores.valid.shape[1]
    removed = np.zeros(m, dtype=bool)
    if ignore.any():
        removed[cols[ignore[rows]]] = True
        keep = ~ignore[rows]
        rows, cols = rows[keep], cols[keep]
        inside_ignored = _points_inside(gt_boxes[ignore], pred_points, width).any(axis=0)
        unmatched = np.ones(m, dtype=bool)
        unmatched[cols] = False
        removed |= inside_ignored & unmatched
    return FrameMatch(rows, cols, removed, scores)


def _points_inside(boxes: np.ndarray, points: np.ndarray, width: float | None) -> np.ndarray:
    b = np.asarray(boxes, dtype=float).reshape(-1, 4)[:, None, :]
    pts = np.asarray(points, dtype=float).reshape(-1, 2)[None, :, :]
    dx = wrapped_dx_array(pts[..., 0], b[..., 0] + b[..., 2] / 2.0, width)
    dy = pts[..., 1] - (b[..., 1] + b[..., 3] / 2.0)
    return (np.abs(dx) <= b[..., 2] / 2.0) & (np.abs(dy) <= b[..., 3] / 2.0)
