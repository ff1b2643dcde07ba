"""Per-frame one-to-one matching of predictions to ground truth (``docs/metrics.md``).

Four rules (``EvaluationSettings.matching``; ``docs/metrics.md``, Matching):

* ``centre_in_box``: the prediction's centre lies inside the ground-truth box (lenient,
  suits tiny far objects); among valid pairs the closest centres are preferred;
* ``centre_distance``: centre distance ``<= tau`` pixels, ``tau`` the configured
  threshold or ``max(5, 0.5 * GT diagonal)``;
* ``iou``: IoU ``>= iou_threshold``; among valid pairs the highest IoU is preferred;
* ``box_overlap``: the two boxes overlap at all (IoU ``> 0``, [P] Figs. 14-15 draw a detection's
  box over its object); among valid pairs the highest IoU is preferred.

Pairs are assigned one-to-one with ``scipy.optimize.linear_sum_assignment`` (the number
of valid matches is maximised first, then the total cost minimised). On periodic (ERP)
images the prediction is shifted by a multiple of the width to the copy closest to the
ground truth before any comparison (``docs/reconstructions.md#erp-seam``, RECON). Rotated ground truth
(``GroundTruthObject.angle_deg``) is compared as rotated: its IoU by polygon clipping
(:mod:`omnibench.camera.rotated`) and "inside" in its own axes; predictions are axis-aligned.

Ignored ground truth (``GroundTruthObject.ignore``) is handled as TrackEval pre-processes
MOTChallenge ground truth: predictions are matched against all ground truth, then the ignored
objects are removed, with what their ``ignore_rule`` says: ``match`` and ``region`` remove the
prediction matched to them (neither true nor false positive; TrackEval's distractors),
``region`` also every other prediction whose centre lies inside the box (an ignore region),
``none`` removes nothing (a MOTChallenge flag-0 row: the prediction stays, and is matched
again against the scored ground truth).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from omnibench.camera import rotated
from omnibench.camera.seam import wrapped_dx_array

#: Cost given to invalid pairs: larger than any sum of valid costs in one frame.
_INVALID = 1e12
_EPS = np.finfo(float).eps
#: The rules decided by the IoU of the two boxes (their pairs are scored by IoU, their CLEAR distance is ``1 - IoU``).
IOU_RULES = frozenset({"iou", "box_overlap"})


def uses_iou(name: str) -> bool:
    """True when the matching rule ``name`` is decided by box IoU (:data:`IOU_RULES`)."""
    return name in IOU_RULES


@dataclass(frozen=True, slots=True)
class MatchRule:
    """A matching rule with its thresholds (from ``EvaluationSettings``).

    Parameters
    ----------
    name : {"centre_in_box", "centre_distance", "iou", "box_overlap"}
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
    """Scores of (ground truth, prediction) pairs, as arrays of one shape.

    For one frame the shape is ``(n, m)`` (ground truth in rows, predictions in columns);
    :class:`FramePairs` computes them for all frames at once as flat arrays.

    Parameters
    ----------
    valid : ndarray of bool
        Pairs allowed by the rule.
    cost : ndarray of float
        Assignment cost of each pair (lower is better; meaningful where valid).
    distance_px : ndarray of float
        Centre distance, seam-aware, pixels.
    iou : ndarray of float or None
        Seam-aware IoU (0 where a prediction has no box); None when not computed (the
        centre rules do not need it; see :func:`box_iou` for matched pairs only).
    inside : ndarray of bool
        Prediction point inside the ground-truth box (seam-aware).
    """

    valid: np.ndarray
    cost: np.ndarray
    distance_px: np.ndarray
    iou: np.ndarray | None
    inside: np.ndarray

    def block(self, sl: slice, shape: tuple[int, int]) -> PairScores:
        """The ``shape`` matrix view of the flat pairs in ``sl``."""
        return self._map(lambda a: a[sl].reshape(shape))

    def subset(self, rows: np.ndarray, cols: np.ndarray) -> PairScores:
        """The scores of the selected rows and columns of a frame matrix."""
        return self._map(lambda a: a[np.ix_(rows, cols)])

    def computed_iou(self) -> np.ndarray:
        """``iou``, which the IoU rules always compute (ValueError when it was not computed)."""
        if self.iou is None:
            raise ValueError("the IoU of these pairs was not computed (a centre rule scored them)")
        return self.iou

    def _map(self, fn: Callable[[np.ndarray], np.ndarray]) -> PairScores:
        """``fn`` applied to every array (an absent ``iou`` stays absent)."""
        return PairScores(fn(self.valid), fn(self.cost), fn(self.distance_px),
                          None if self.iou is None else fn(self.iou), fn(self.inside))


def pair_scores(gt_boxes: np.ndarray, pred_boxes: np.ndarray, pred_points: np.ndarray, rule: MatchRule,
                width: float | None, *, with_iou: bool | None = None, gt_angles: np.ndarray | None = None
                ) -> PairScores:
    """Score ground-truth boxes against predictions, element-wise on broadcastable arrays.

    Parameters
    ----------
    gt_boxes : ndarray, shape (..., 4)
        Ground-truth ``(x, y, w, h)`` in the prediction's image.
    pred_boxes : ndarray, shape (..., 4)
        Predicted boxes (rows of NaN when a prediction has no box).
    pred_points : ndarray, shape (..., 2)
        Predicted positions (``p_det`` or ``p_est``), used by the centre rules.
    rule : MatchRule
        Matching rule.
    width : float or None
        Image width when x is periodic, else None.
    with_iou : bool, optional
        Compute the IoU of every pair (default: only for the ``iou`` rule).
    gt_angles : ndarray, shape (...), optional
        Rotation of each ground-truth box in degrees (None = none is rotated).
    """
    g = np.asarray(gt_boxes, dtype=float)
    pts = np.asarray(pred_points, dtype=float)
    gw, gh = g[..., 2], g[..., 3]
    iou = box_iou(g, pred_boxes, width, gt_angles) if (with_iou or uses_iou(rule.name)) else None
    return _scores(g[..., 0] + gw / 2.0, g[..., 1] + gh / 2.0, gw, gh, pts[..., 0], pts[..., 1], iou, rule, width,
                   gt_angles)


def _scores(gcx: np.ndarray, gcy: np.ndarray, gw: np.ndarray, gh: np.ndarray, ptx: np.ndarray, pty: np.ndarray,
            iou: np.ndarray | None, rule: MatchRule, width: float | None,
            gangle: np.ndarray | None = None) -> PairScores:
    """Pair scores from ground-truth centres, sizes (and rotations) and prediction points (broadcastable)."""
    dx = wrapped_dx_array(ptx, gcx, width)
    dy = pty - gcy
    distance = np.hypot(dx, dy)
    if gangle is not None and np.any(np.asarray(gangle) != 0):
        inside = rotated.inside(dx, dy, gw, gh, gangle)
    else:
        inside = (np.abs(dx) <= gw / 2.0) & (np.abs(dy) <= gh / 2.0)
    valid: np.ndarray
    if rule.name == "centre_in_box":
        valid, cost = inside, distance
    elif rule.name == "centre_distance":
        tau = (rule.distance_threshold_px if rule.distance_threshold_px is not None
               else np.maximum(5.0, 0.5 * np.hypot(gw, gh)))
        valid, cost = distance <= tau, distance
    elif rule.name in IOU_RULES:
        if iou is None:
            raise ValueError(f"the {rule.name!r} rule scores pairs by their IoU, which was not computed")
        valid = iou >= rule.iou_threshold - _EPS if rule.name == "iou" else iou > 0.0
        cost = 1.0 - iou
    else:
        raise ValueError(f"unknown matching rule {rule.name!r}")
    finite = np.isfinite(distance)
    return PairScores(valid & np.isfinite(cost), cost, distance, iou, inside & finite)


def box_iou(gt_boxes: np.ndarray, pred_boxes: np.ndarray, width: float | None,
            gt_angles: np.ndarray | None = None) -> np.ndarray:
    """Element-wise seam-aware IoU of broadcastable ``(..., 4)`` boxes (0 for NaN boxes).

    The prediction is shifted by a multiple of ``width`` to the copy whose centre is
    closest to the ground truth's before intersecting. Ground-truth boxes with a non-zero
    ``gt_angles`` (degrees, broadcastable to the result) are intersected as rotated boxes.
    """
    g = np.asarray(gt_boxes, dtype=float)
    p = np.asarray(pred_boxes, dtype=float)
    gx, gy, gw, gh = g[..., 0], g[..., 1], g[..., 2], g[..., 3]
    pw, ph = p[..., 2], p[..., 3]
    gcx = gx + gw / 2.0
    px = gcx + wrapped_dx_array(p[..., 0] + pw / 2.0, gcx, width) - pw / 2.0
    ix = np.minimum(gx + gw, px + pw) - np.maximum(gx, px)
    iy = np.minimum(gy + gh, p[..., 1] + ph) - np.maximum(gy, p[..., 1])
    inter = np.clip(ix, 0.0, None) * np.clip(iy, 0.0, None)
    union = gw * gh + pw * ph - inter
    ok = union > 0  # False for NaN boxes
    out = np.where(ok, inter / np.where(ok, union, 1.0), 0.0)
    if gt_angles is not None:
        angle = np.broadcast_to(np.asarray(gt_angles, dtype=float), out.shape)
        turned = np.flatnonzero(angle != 0)
        if len(turned):
            gb = [np.broadcast_to(v, out.shape).ravel() for v in (gx, gy, gw, gh)]
            pb = [np.broadcast_to(v, out.shape).ravel() for v in (px, p[..., 1], pw, ph)]
            flat, angles = out.ravel(), angle.ravel()
            for k in turned:
                flat[k] = rotated.rotated_iou((gb[0][k], gb[1][k], gb[2][k], gb[3][k], angles[k]),
                                              (pb[0][k], pb[1][k], pb[2][k], pb[3][k], 0.0))
            out = flat.reshape(out.shape)
    return out


def frame_pair_scores(gt_boxes: np.ndarray, pred_boxes: np.ndarray, pred_points: np.ndarray, rule: MatchRule,
                      width: float | None, *, with_iou: bool | None = None,
                      gt_angles: np.ndarray | None = None) -> PairScores:
    """Scores of ``n`` ground-truth boxes (rows) against ``m`` predictions (columns) of one frame."""
    g = np.asarray(gt_boxes, dtype=float).reshape(-1, 4)[:, None, :]
    p = np.asarray(pred_boxes, dtype=float).reshape(-1, 4)[None, :, :]
    pts = np.asarray(pred_points, dtype=float).reshape(-1, 2)[None, :, :]
    angles = None if gt_angles is None else np.asarray(gt_angles, dtype=float).reshape(-1, 1)
    return pair_scores(g, p, pts, rule, width, with_iou=with_iou, gt_angles=angles)


#: Most (ground truth, prediction) pairs :class:`FramePairs` holds scored at once (about 7 MB of scores): the
#: frames are scored block by block, so memory does not grow with the length of a sequence.
BLOCK_PAIRS = 1 << 18


class FramePairs:
    """All same-frame (ground truth, prediction) pairs of two frame-sorted tables, scored block by block.

    The hot path of evaluation. Only *candidate* pairs are scored, vectorised over a block of
    consecutive frames: pairs whose horizontal offset (seam-aware) is within a gate that every
    pair able to match, or to have a positive HOTA similarity, satisfies (``max(w/2, tau)`` for
    the centre rules, half the summed box widths for ``iou`` and ``box_overlap``; the gates
    are computed once for the whole sequence); the other pairs of a frame get the scores of an
    impossible pair (not valid, distance ``inf``, IoU 0). :meth:`frames` yields each frame's
    matrix as a view into its block's scores, which are computed when the block is reached:
    a block holds at most ``block_pairs`` pairs (a frame with more is a block of its own), so
    memory is bounded by the block, not by the sequence.

    Parameters
    ----------
    gt_frames, pred_frames : ndarray of int
        Frame of each ground-truth and prediction row, both sorted.
    gt_boxes, pred_boxes, pred_points : ndarray
        Rows ``(x, y, w, h)`` and ``(x, y)``.
    rule : MatchRule
        Matching rule.
    width : float or None
        Image width when periodic.
    gt_angles : ndarray, optional
        Rotation of each ground-truth box in degrees (None = none is rotated).
    block_pairs : int
        Most pairs scored at once (:data:`BLOCK_PAIRS`).
    """

    def __init__(self, gt_frames: np.ndarray, pred_frames: np.ndarray, gt_boxes: np.ndarray, pred_boxes: np.ndarray,
                 pred_points: np.ndarray, rule: MatchRule, width: float | None,
                 gt_angles: np.ndarray | None = None, block_pairs: int = BLOCK_PAIRS) -> None:
        self._gf = np.asarray(gt_frames, dtype=np.int64)
        self._pf = np.asarray(pred_frames, dtype=np.int64)
        self._gb = np.asarray(gt_boxes, dtype=float).reshape(-1, 4)
        self._pb = np.asarray(pred_boxes, dtype=float).reshape(-1, 4)
        self._pts = np.asarray(pred_points, dtype=float).reshape(-1, 2)
        self._rule, self._width, self._block_pairs = rule, width, max(1, int(block_pairs))
        frames = np.union1d(self._gf, self._pf)
        g_start = np.searchsorted(self._gf, frames, side="left")
        p_start = np.searchsorted(self._pf, frames, side="left")
        n = np.searchsorted(self._gf, frames, side="right") - g_start
        m = np.searchsorted(self._pf, frames, side="right") - p_start
        self._frames, self._g, self._p, self._n, self._m = frames, g_start, p_start, n, m
        self._off = np.concatenate([[0], np.cumsum(n * m)])
        self._angles: np.ndarray | None = None
        gate_boxes = self._gb
        if gt_angles is not None and np.any(np.asarray(gt_angles) != 0):
            self._angles = angles = np.asarray(gt_angles, dtype=float).reshape(-1)
            g = self._gb
            aw, ah = rotated.aabb_size(g[:, 2], g[:, 3], angles)  # gate on the box around each rotated one
            gate_boxes = np.column_stack([g[:, 0] + (g[:, 2] - aw) / 2.0, g[:, 1] + (g[:, 3] - ah) / 2.0, aw, ah])
        self._gate_cx = gate_boxes[:, 0] + gate_boxes[:, 2] / 2.0
        self._gate = _gates(gate_boxes, self._pb, self._pts, rule, width)

    def frames(self) -> Iterator[tuple[int, slice, slice, PairScores]]:
        """Yield ``(frame, gt_slice, pred_slice, scores)`` for every frame with rows on either side."""
        for block in self.blocks():
            for j in range(len(block.frames)):
                yield block.frame(j)

    def blocks(self) -> Iterator[PairBlock]:
        """Yield the blocks of consecutive frames as they are scored (:class:`PairBlock`), in frame order."""
        k, count = 0, len(self._frames)
        while k < count:
            stop = max(k + 1, int(np.searchsorted(self._off, self._off[k] + self._block_pairs, side="right")) - 1)
            stop = min(stop, count)
            base = int(self._off[k])
            yield PairBlock(self._frames[k:stop], self._g[k:stop], self._p[k:stop], self._n[k:stop],
                            self._m[k:stop], self._off[k:stop + 1] - base, self._block(k, stop))
            k = stop

    def _block(self, k0: int, k1: int) -> PairScores:
        """The dense scores of frames ``k0 .. k1 - 1`` (frame-major, gt rows, predictions), flat."""
        g0, g1 = int(self._g[k0]), int(self._g[k1 - 1] + self._n[k1 - 1])
        p0, p1 = int(self._p[k0]), int(self._p[k1 - 1] + self._m[k1 - 1])
        gf, pf = self._gf[g0:g1], self._pf[p0:p1]
        g, pb, pts = self._gb[g0:g1], self._pb[p0:p1], self._pts[p0:p1]
        first = int(self._frames[k0])
        if self._gate is None:
            gi, pj = _all_pairs(gf, pf)
        else:
            gi, pj = _within_gate(gf - first, pf - first, self._gate_cx[g0:g1], self._gate[g0:g1], pts[:, 0],
                                  self._width)
        rule, width = self._rule, self._width
        gw, gh = g[:, 2], g[:, 3]
        ga = None if self._angles is None else self._angles[g0:g1][gi]
        iou = box_iou(g[gi], pb[pj], width, ga) if uses_iou(rule.name) else None
        cand = _scores((g[:, 0] + gw / 2.0)[gi], (g[:, 1] + gh / 2.0)[gi], gw[gi], gh[gi], pts[pj, 0], pts[pj, 1],
                       iou, rule, width, ga)
        # scatter the candidates into the dense per-frame matrices of the block
        frames = self._frames[k0:k1]
        k = np.searchsorted(frames, gf[gi])
        off = self._off[k0:k1 + 1] - self._off[k0]
        m = self._m[k0:k1]
        flat = off[k] + (gi - (self._g[k0:k1][k] - g0)) * m[k] + (pj - (self._p[k0:k1][k] - p0))
        total = int(off[-1])
        dense = PairScores(np.zeros(total, bool), np.full(total, np.inf), np.full(total, np.inf),
                           None if iou is None else np.zeros(total), np.zeros(total, bool))
        for name in PairScores.__slots__:
            target = getattr(dense, name)
            if target is not None:
                target[flat] = getattr(cand, name)
        return dense


@dataclass(frozen=True, slots=True)
class PairBlock:
    """The scores of a block of consecutive frames (:meth:`FramePairs.blocks`), flat, frame after frame.

    Parameters
    ----------
    frames : ndarray of int
        The block's frames.
    gt_start, pred_start, gt_count, pred_count : ndarray of int
        Per frame, its first ground-truth and prediction row (in the whole tables) and their numbers ``n``, ``m``.
    offsets : ndarray of int
        Start of each frame's ``n x m`` pairs (row-major) in ``scores``, and the end of the last one.
    scores : PairScores
        The flat scores of every pair of the block.
    """

    frames: np.ndarray
    gt_start: np.ndarray
    pred_start: np.ndarray
    gt_count: np.ndarray
    pred_count: np.ndarray
    offsets: np.ndarray
    scores: PairScores

    def frame(self, j: int) -> tuple[int, slice, slice, PairScores]:
        """``(frame, gt_slice, pred_slice, scores)`` of the block's ``j``-th frame (its ``(n, m)`` matrix view)."""
        n, m = int(self.gt_count[j]), int(self.pred_count[j])
        g, p = int(self.gt_start[j]), int(self.pred_start[j])
        sl = slice(int(self.offsets[j]), int(self.offsets[j + 1]))
        return int(self.frames[j]), slice(g, g + n), slice(p, p + m), self.scores.block(sl, (n, m))

    def valid_pairs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Every valid pair of the block: ``(frame_position, gt_row, pred_row, flat_index)``.

        ``frame_position`` indexes the block's frames; ``gt_row`` and ``pred_row`` are rows of the whole tables;
        ``flat_index`` indexes ``scores``. Pairs come frame by frame, row-major within a frame.
        """
        flat = np.flatnonzero(self.scores.valid)
        k = np.searchsorted(self.offsets, flat, side="right") - 1
        local = flat - self.offsets[k]
        m = self.pred_count[k]
        return k, self.gt_start[k] + local // m, self.pred_start[k] + local % m, flat


def competing_frames(frame_position: np.ndarray, gt_row: np.ndarray, pred_row: np.ndarray,
                     frames: int) -> np.ndarray:
    """Per frame of a block, whether two of its valid pairs share a ground-truth row or a prediction row.

    In the other frames the valid pairs are the assignment itself (:func:`unique_pairs`).
    """
    out = np.zeros(frames, dtype=bool)
    for rows in (gt_row, pred_row):
        if len(rows) > 1:
            order = np.argsort(rows, kind="stable")
            twice = rows[order][1:] == rows[order][:-1]
            out[frame_position[order][1:][twice]] = True
    return out


def _gates(g: np.ndarray, pb: np.ndarray, pts: np.ndarray, rule: MatchRule, width: float | None) -> np.ndarray | None:
    """Per ground-truth row, the x offset (seam-aware) within which a prediction's point may pair with it; None
    when the gates are as wide as the periodic image (every same-frame pair is then a candidate)."""
    px = pts[:, 0]
    if uses_iou(rule.name):
        widths = pb[:, 2][np.isfinite(pb[:, 2])]
        offset = np.abs(pb[:, 0] + pb[:, 2] / 2.0 - px)
        offset = offset[np.isfinite(offset)]
        gate = (g[:, 2] + (widths.max() if len(widths) else 0.0)) / 2.0 + (offset.max() if len(offset) else 0.0)
    else:
        tau = (np.full(len(g), rule.distance_threshold_px) if rule.distance_threshold_px is not None
               else np.maximum(5.0, 0.5 * np.hypot(g[:, 2], g[:, 3])))
        gate = np.maximum(g[:, 2] / 2.0, tau)
    gate = gate + 1e-6
    if width is not None and len(g) and len(pts) and not np.all(gate < width / 2.0):
        return None
    return np.asarray(gate, dtype=float)


def _within_gate(gt_frames: np.ndarray, pred_frames: np.ndarray, gcx: np.ndarray, gate: np.ndarray, px: np.ndarray,
                 width: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Same-frame (gt row, prediction row) pairs whose seam-aware x offset is within the gate."""
    if len(gt_frames) == 0 or len(pred_frames) == 0:
        return np.empty(0, np.int64), np.empty(0, np.int64)
    finite_p = np.isfinite(px)
    if width is not None:
        rows = np.flatnonzero(finite_p)
        # each prediction also at x - W and x + W, so that a window around any centre sees its nearest copy
        rows = np.concatenate([rows, rows, rows])
        xs = np.concatenate([px[finite_p] - width, px[finite_p], px[finite_p] + width])
    else:
        rows = np.flatnonzero(finite_p)
        xs = px[finite_p]
    if len(rows) == 0:
        return np.empty(0, np.int64), np.empty(0, np.int64)
    lo_x = min(float(xs.min()), float(np.nanmin(gcx - gate)))
    span = max(float(xs.max()), float(np.nanmax(gcx + gate))) - lo_x + 1.0
    keys = pred_frames[rows] * span + (xs - lo_x)
    order = np.argsort(keys, kind="stable")
    keys, rows = keys[order], rows[order]
    base = gt_frames * span - lo_x
    lo = np.searchsorted(keys, base + gcx - gate, side="left")
    hi = np.searchsorted(keys, base + gcx + gate, side="right")
    counts = np.where(np.isfinite(gcx), hi - lo, 0)
    gi = np.repeat(np.arange(len(gcx)), counts)
    start = np.concatenate([[0], np.cumsum(counts)])
    pj = rows[np.repeat(lo, counts) + np.arange(start[-1]) - np.repeat(start[:-1], counts)]
    return gi, pj


def _all_pairs(gt_frames: np.ndarray, pred_frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every same-frame pair (frame by frame, ground-truth row by row)."""
    frames = np.union1d(gt_frames, pred_frames)
    p_start = np.searchsorted(pred_frames, frames, side="left")
    m = np.searchsorted(pred_frames, frames, side="right") - p_start
    frame_of_gt = np.searchsorted(frames, gt_frames)
    m_row = m[frame_of_gt]
    row_off = np.concatenate([[0], np.cumsum(m_row)])
    gi = np.repeat(np.arange(len(gt_frames)), m_row)
    pj = np.repeat(p_start[frame_of_gt] - row_off[:-1], m_row) + np.arange(row_off[-1])
    return gi, pj


def unique_pairs(valid: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """The valid pairs of an ``(n, m)`` matrix as ``(rows, cols)`` when no row and no column has two of them, else None.

    Then the valid pairs are the only assignment with the most valid pairs, which the solver returns whatever the
    costs (an invalid pair costs more than any sum of valid ones), rows ascending as it gives them: the solver is
    skipped, with the same result, in the frames where no two objects compete for a prediction (most of them).
    """
    rows, cols = np.nonzero(valid)
    if len(rows) > 1 and ((rows[1:] == rows[:-1]).any() or len(set(cols.tolist())) < len(cols)):
        return None
    return rows, cols


def assign(scores: PairScores) -> tuple[np.ndarray, np.ndarray]:
    """One-to-one assignment among valid pairs: ``(gt_rows, pred_cols)``."""
    from omnibench.evaluation.lsap import linear_sum_assignment

    n, m = scores.valid.shape
    if n == 0 or m == 0 or not scores.valid.any():
        return np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp)
    single = unique_pairs(scores.valid)
    if single is not None:
        return single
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


def match_frame(scores: PairScores, gt_ignore: np.ndarray, gt_rule: np.ndarray | None = None) -> FrameMatch:
    """Match one frame from its ``(n, m)`` scores, handling ignored ground truth as TrackEval does.

    Parameters
    ----------
    scores : PairScores
        The frame's ``(n, m)`` scores.
    gt_ignore : ndarray of bool, shape (n,)
        Ignored ground truth.
    gt_rule : ndarray of str, shape (n,), optional
        Each object's ``ignore_rule`` (module docstring); None = ``region`` for all.
    """
    rows, cols = assign(scores)
    ignore = np.asarray(gt_ignore, dtype=bool)
    m = scores.valid.shape[1]
    removed = np.zeros(m, dtype=bool)
    if ignore.any():
        rule = np.full(len(ignore), "region", dtype=object) if gt_rule is None else np.asarray(gt_rule, dtype=object)
        removes = ignore & (rule != "none")
        removed[cols[removes[rows]]] = True
        freed = (ignore & ~removes)[rows].any()
        keep = ~ignore[rows]
        rows, cols = rows[keep], cols[keep]
        unmatched = np.ones(m, dtype=bool)
        unmatched[cols] = False
        removed |= scores.inside[ignore & (rule == "region")].any(axis=0) & unmatched
        if freed:  # predictions taken by rows that remove nothing compete again for the scored ground truth
            g, p = np.flatnonzero(~ignore), np.flatnonzero(~removed)
            r, c = assign(scores.subset(g, p))
            rows, cols = g[r], p[c]
    return FrameMatch(rows, cols, removed, scores)
