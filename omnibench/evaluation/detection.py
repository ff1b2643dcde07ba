"""Detection-to-ground-truth matching of a whole job, frame by frame (``docs/metrics.md``).

The output is the per-frame *match table*: one row per ground-truth instance and one row
per detection of the scored frames, saying what matched what. Detection rate, false
positives and localisation are all computed from it.

The [P] group rule (Sec. V-A: pedestrians walking together may be detected as one
object) applies to the detection rate only: a member of a walking group counts as
detected when another member of its group is matched in that frame, or when a detection
left unmatched matches the union box of the group. It never changes true/false
positives (and never the MOT metrics).

A detection left over by the one-to-one assignment that still satisfies the matching rule
with a (non-ignored) ground-truth object of its frame is a *duplicate*: a fragment or a
second detection of an object that is there (a car split into two blobs by a window, a
pedestrian and its attached shadow). [P] counts false positives as detections of no
moving object (Table 1); duplicates are therefore kept apart from false positives and
reported on their own, and the strict one-to-one rate counts them as false (RECON,
``docs/reconstructions.md#false-positive-rate``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from omnibench.evaluation.matching import (
    FramePairs,
    MatchRule,
    PairScores,
    box_iou,
    competing_frames,
    frame_pair_scores,
    match_frame,
)
from omnibench.evaluation.scored_rows import scored_sorted

if TYPE_CHECKING:
    import pandas as pd

#: Matched pairs whose IoU is computed at once (element-wise, so the slices give the same values).
_IOU_ROWS = 1 << 18

#: Status of a detection row in the match table.
TP, FP, IGNORED, DUPLICATE = "tp", "fp", "ignored", "duplicate"


def match_detections(gt: pd.DataFrame, detections: pd.DataFrame, rule: MatchRule, width: float | None,
                     frames: tuple[int, int]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Match the detections of the scored ``frames`` to the ground truth.

    Parameters
    ----------
    gt : DataFrame
        Ground-truth table (:func:`omnibench.evaluation.ground_truth.ground_truth_table`),
        sorted by frame.
    detections : DataFrame
        Detection records (``omnibench.records.DETECTION_COLUMNS``).
    rule : MatchRule
        Matching rule.
    width : float or None
        Image width when periodic.
    frames : tuple of int
        Half-open range of scored frames.

    Returns
    -------
    gt_matches : DataFrame
        ``gt`` plus ``det`` (matched detection or -1), ``distance_px``, ``iou`` (NaN when
        unmatched) and ``group_detected``.
    det_matches : DataFrame
        Scored detections plus ``gt`` (matched index within the frame or -1), ``object``
        (matched object key or -1) and ``status`` (``tp``, ``fp``, ``duplicate`` or ``ignored``).
    """
    import pandas as pd

    det = scored_sorted(detections, frames, ("frame", "det"))
    gt = gt.reset_index(drop=True)
    g_frame = gt["frame"].to_numpy()
    g_boxes = gt[["x", "y", "w", "h"]].to_numpy(float)
    g_ignore = gt["ignore"].to_numpy(bool)
    g_rule = gt["ignore_rule"].to_numpy(object)
    g_group = gt["group_id"].to_numpy()
    g_object = gt["object"].to_numpy()
    g_index = gt["gt"].to_numpy()
    d_boxes = det[["x", "y", "w", "h"]].to_numpy(float)
    d_points = det[["cx", "cy"]].to_numpy(float)

    st = _JobMatch(g_ignore, g_rule, g_group, g_boxes, g_index, g_object, d_boxes, d_points, det["det"].to_numpy(),
                   rule, width)
    g_angle = gt["angle_deg"].to_numpy(float)
    pairs = FramePairs(g_frame, det["frame"].to_numpy(), g_boxes, d_boxes, d_points, rule, width, g_angle)
    g_special = g_ignore | (g_group >= 0)  # rows whose frame needs the whole per-frame rules
    for block in pairs.blocks():
        k, gi, di, flat = block.valid_pairs()
        plain = ~competing_frames(k, gi, di, len(block.frames))
        g0 = int(block.gt_start[0])
        special = g_special[g0:g0 + int(block.gt_count.sum())]
        plain[np.repeat(np.arange(len(block.frames)), block.gt_count)[special]] = False
        # where no two pairs compete and no object is ignored or in a group, the valid pairs are the matches (the
        # assignment of match_frame) and no detection is left with a valid pair (no duplicate)
        easy = plain[k]
        st.matched(gi[easy], di[easy], block.scores.distance_px[flat[easy]])
        for j in np.flatnonzero(~plain & (block.gt_count > 0)).tolist():
            st.frame(*block.frame(j)[1:])  # a frame without ground truth has only false positives
    matched = np.flatnonzero(st.g_row >= 0)
    g_iou = np.full(len(gt), np.nan)
    for a in range(0, len(matched), _IOU_ROWS):  # in slices: box_iou's temporaries stay small on long clips
        rows = matched[a:a + _IOU_ROWS]
        g_iou[rows] = box_iou(g_boxes[rows], d_boxes[st.g_row[rows]], width, g_angle[rows])
    gt_matches = gt.assign(det=st.g_det, distance_px=st.g_px, iou=g_iou,
                           group_detected=st.g_group_hit | (st.g_det >= 0))
    det_matches = det.assign(gt=st.d_gt, object=st.d_object, status=pd.array(st.d_status, dtype="string"))
    return gt_matches, det_matches


@dataclass
class _JobMatch:
    """The ground-truth and detection columns of a job and the match arrays being filled."""

    g_ignore: np.ndarray
    g_rule: np.ndarray
    g_group: np.ndarray
    g_boxes: np.ndarray
    g_index: np.ndarray
    g_object: np.ndarray
    d_boxes: np.ndarray
    d_points: np.ndarray
    d_index: np.ndarray
    rule: MatchRule
    width: float | None
    g_det: np.ndarray = field(init=False)
    g_row: np.ndarray = field(init=False)  # matched row of the detection table
    g_px: np.ndarray = field(init=False)
    g_group_hit: np.ndarray = field(init=False)
    d_gt: np.ndarray = field(init=False)
    d_object: np.ndarray = field(init=False)
    d_status: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        n, m = len(self.g_index), len(self.d_index)
        self.g_det = np.full(n, -1, dtype=np.int64)
        self.g_row = np.full(n, -1, dtype=np.int64)
        self.g_px = np.full(n, np.nan)
        self.g_group_hit = np.zeros(n, dtype=bool)
        self.d_gt = np.full(m, -1, dtype=np.int64)
        self.d_object = np.full(m, -1, dtype=np.int64)
        self.d_status = np.full(m, FP, dtype=object)

    def matched(self, gi: np.ndarray, di: np.ndarray, distance_px: np.ndarray) -> None:
        """Record the matches of ground-truth rows ``gi`` to detection rows ``di``."""
        self.g_det[gi] = self.d_index[di]
        self.g_row[gi] = di
        self.g_px[gi] = distance_px
        self.d_gt[di] = self.g_index[gi]
        self.d_object[di] = self.g_object[gi]
        self.d_status[di] = TP

    def frame(self, gs: slice, ds: slice, scores: PairScores) -> None:
        """One frame by the whole rules: assignment, ignored objects, walking groups, duplicates."""
        fm = match_frame(scores, self.g_ignore[gs], self.g_rule[gs])
        self.matched(fm.gt_rows + gs.start, fm.pred_cols + ds.start, scores.distance_px[fm.gt_rows, fm.pred_cols])
        self.d_status[np.flatnonzero(fm.removed) + ds.start] = IGNORED
        groups = self.g_group[gs]
        if (groups >= 0).any():
            free = np.flatnonzero(self.d_status[ds] == FP)
            self.g_group_hit[gs] = _group_detected(groups, self.g_det[gs] >= 0, self.g_boxes[gs],
                                                   self.d_boxes[ds][free], self.d_points[ds][free], self.rule,
                                                   self.width)
        left = np.flatnonzero(self.d_status[ds] == FP)
        if len(left):
            on_object = scores.valid[~self.g_ignore[gs]][:, left].any(axis=0)
            self.d_status[left[on_object] + ds.start] = DUPLICATE


def _group_detected(groups: np.ndarray, matched: np.ndarray, boxes: np.ndarray, free_boxes: np.ndarray,
                    free_points: np.ndarray, rule: MatchRule, width: float | None) -> np.ndarray:
    """Members of walking groups satisfied by a matched member or by one free detection of the whole group."""
    hit = np.zeros(len(groups), dtype=bool)
    for g in np.unique(groups[groups >= 0]):
        members = groups == g
        if matched[members].any():
            hit |= members
        elif len(free_boxes):
            union = _union(boxes[members], width)
            if frame_pair_scores(union, free_boxes, free_points, rule, width).valid.any():
                hit |= members
    return hit


def _union(boxes: np.ndarray, width: float | None) -> np.ndarray:
    """Union box of ``boxes`` (rows ``x, y, w, h``), each aligned across the seam to the first."""
    x = boxes[:, 0].copy()
    if width is not None:
        cx = x + boxes[:, 2] / 2.0
        shift = np.round((cx[0] - cx) / width) * width
        x = x + shift
    x0, y0 = x.min(), boxes[:, 1].min()
    x1, y1 = (x + boxes[:, 2]).max(), (boxes[:, 1] + boxes[:, 3]).max()
    return np.array([x0, y0, x1 - x0, y1 - y0])
