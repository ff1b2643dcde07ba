"""Tracking metrics of one job (``docs/metrics.md``).

* [P]'s figures (RECON definitions, ``docs/reconstructions.md#tracking-error-figures``): the mean innovation ``|p_pred - p_det|`` in
  pixels over (track, detection) associations (the paper's 1.67 px; a measure of the
  motion model, not of accuracy against ground truth), and the *matching error rate*:
  associations whose detection belongs to another ground-truth object than the track's
  majority object, over all associations whose detection is matched to ground truth.
* Position error of the estimate ``p_est`` against the ground-truth box centre, pixels;
  in metres where the clip's camera geometry exists, as the ground-plane distance
  between the ground points of the two bottom centres (the track's bottom centre is
  ``p_est`` moved down by half its box height; ``docs/reconstructions.md#ground-distance``; RECON).
* CLEAR-MOT and identity metrics (:mod:`omnibench.evaluation.clear`) and HOTA
  (:mod:`omnibench.evaluation.hota`), with tracks matched to ground truth by the
  configured rule; ignored ground truth is pre-processed as MOTChallenge does. On a clip
  whose annotation is not exhaustive (``annotated_only``), a track that overlaps no
  annotated object of its frame (ignored ones included: their ignore regions) is dropped
  from that frame before CLEAR-MOT, identity and HOTA, as partially annotated benchmarks
  do: it may follow an unlabelled mover and can be called neither right nor wrong. Overlap
  = the boxes intersect (seam-aware), or, for a track without a box, its point lies inside
  the object's box (RECON).
* On a clip without track ids (``identities`` False) only what needs no ground-truth
  identity is computed: the innovation and the position errors (each frame's one-to-one
  match of tracks to ground truth). The matching error rate needs the object behind each
  detection, CLEAR-MOT counts identity switches, IDF1 and HOTA's AssA score identities, and
  CLEAR's and HOTA's matching depend on them: none of these is computed (``docs/metrics.md``).

HOTA needs a similarity in ``[0, 1]``: IoU for the ``iou`` rule, else
``max(0, 1 - d / tau)`` with ``d`` the centre distance and ``tau`` the centre-distance
threshold (``max(5, 0.5 * GT diagonal)`` by default), like TrackEval's Euclidean
similarity (RECON for the centre rules).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np

from omnibench.camera.seam import wrapped_dx_array
from omnibench.evaluation.clear import ClearAccumulator, ClearCounts
from omnibench.evaluation.hota import HotaCounts, HotaFrame, SparseFrames, hota_sparse
from omnibench.evaluation.matching import (
    FramePairs,
    MatchRule,
    PairBlock,
    PairScores,
    box_iou,
    competing_frames,
    match_frame,
)
from omnibench.evaluation.scored_rows import scored_sorted

if TYPE_CHECKING:
    import pandas as pd

    from omnibench.evaluation.ground_truth import GroundModel


@dataclass
class TrackingCounts:
    """Summable tracking state of one job.

    Parameters
    ----------
    innovation_sum_px, innovation_pairs : float, int
        Sum of ``|p_pred - p_det|`` and number of associations with a prediction.
    wrong_associations, associations : int
        Matching-error numerator and denominator.
    position_sum_px, position_pairs : float, int
        Sum of ``|p_est - GT centre|`` over matched (track, ground truth) pairs and their number.
    position_sum_m, position_pairs_m : float, int
        The same in metres, for pairs whose ground distance and camera scale are known.
    clear : ClearCounts
        CLEAR-MOT and identity counts.
    hota : HotaCounts
        HOTA per-threshold counts.
    annotated_only : bool
        CLEAR-MOT, identity and HOTA scored only tracks on annotated objects (module docstring).
    dropped_predictions : int
        Track boxes (track x frame) dropped for that reason.
    identities : bool
        The ground truth had track ids: matching errors, CLEAR-MOT, identity and HOTA were computed.
    """

    innovation_sum_px: float = 0.0
    innovation_pairs: int = 0
    wrong_associations: int = 0
    associations: int = 0
    position_sum_px: float = 0.0
    position_pairs: int = 0
    position_sum_m: float = 0.0
    position_pairs_m: int = 0
    clear: ClearCounts = field(default_factory=ClearCounts)
    hota: HotaCounts = field(default_factory=HotaCounts)
    annotated_only: bool = False
    dropped_predictions: int = 0
    identities: bool = True


def innovation(tracks: pd.DataFrame, detections: pd.DataFrame, width: float | None) -> tuple[float, int]:
    """Sum and count of ``|p_pred - p_det|`` over associations with a prediction (px)."""
    assoc = tracks[(tracks["det"] >= 0) & tracks["pred_x"].notna()]
    joined = assoc.merge(detections[["frame", "det", "cx", "cy"]], on=["frame", "det"], how="inner")
    if joined.empty:
        return 0.0, 0
    dx = wrapped_dx_array(joined["pred_x"].to_numpy(float), joined["cx"].to_numpy(float), width)
    dy = joined["pred_y"].to_numpy(float) - joined["cy"].to_numpy(float)
    return float(np.hypot(dx, dy).sum()), len(joined)


def matching_errors(tracks: pd.DataFrame, det_matches: pd.DataFrame) -> tuple[int, int]:
    """Wrong associations and associations whose detection matched a ground-truth object."""
    assoc = tracks.loc[tracks["det"] >= 0, ["frame", "track_id", "det"]]
    joined = assoc.merge(det_matches[["frame", "det", "object", "status"]], on=["frame", "det"], how="inner")
    joined = joined[joined["status"] == "tp"]
    if joined.empty:
        return 0, 0
    per_pair = joined.groupby(["track_id", "object"]).size().rename("n").reset_index()
    per_pair = per_pair.sort_values(["track_id", "n", "object"], ascending=[True, False, True], kind="stable")
    majority = per_pair.drop_duplicates("track_id").set_index("track_id")["object"]
    wrong = joined["object"].to_numpy() != majority.loc[joined["track_id"]].to_numpy()
    return int(wrong.sum()), len(joined)


class PairScorer(Protocol):
    """What turns one frame's pair scores into CLEAR distances and HOTA similarities."""

    @property
    def iou_distances(self) -> bool:
        """True when the distances are ``1 - IoU``."""

    def distances(self, scores: PairScores) -> np.ndarray:
        """Distance matrix, NaN where a pair may not match."""

    def similarity(self, scores: PairScores, gt_boxes: np.ndarray) -> np.ndarray:
        """Similarity matrix in ``[0, 1]``."""


def track_metrics(gt: pd.DataFrame, tracks: pd.DataFrame, detections: pd.DataFrame, det_matches: pd.DataFrame,
                  rule: MatchRule, width: float | None, frames: tuple[int, int], geometry: GroundModel | None = None, *,
                  scorer: PairScorer, annotated_only: bool = False, identities: bool = True) -> TrackingCounts:
    """All tracking metrics of one job.

    Parameters
    ----------
    gt : DataFrame
        Ground-truth table of the scored frames, sorted by frame (``track_id`` needed).
    tracks, detections : DataFrame
        Track and detection records (``omnibench.records``).
    det_matches : DataFrame
        Detection match table (:func:`omnibench.evaluation.detection.match_detections`).
    rule : MatchRule
        Matching rule used between tracks and ground truth.
    width : float or None
        Image width when periodic.
    frames : tuple of int
        Half-open range of scored frames.
    geometry : GroundGeometry or PinholeCamera, optional
        Ground model at the detector's image size (``omnibench.clips.camera.geometry_for``);
        None when the camera is not calibrated.
    scorer : PairScorer
        Gives each frame's CLEAR distances and HOTA similarities (the tracking metric family).
    annotated_only : bool
        Drop tracks that overlap no annotated object of their frame before CLEAR-MOT, identity
        and HOTA (a clip whose annotation is not exhaustive; module docstring).
    identities : bool
        The ground truth carries track ids; False computes only the innovation and the
        position errors (module docstring).
    """
    tracks = scored_sorted(tracks, frames, ("frame", "track_id"))
    out = TrackingCounts(annotated_only=annotated_only and identities, identities=identities)
    out.innovation_sum_px, out.innovation_pairs = innovation(tracks, detections, width)
    if identities:
        out.wrong_associations, out.associations = matching_errors(tracks, det_matches)

    acc = ClearAccumulator(iou_distances=scorer.iou_distances)
    hota = _SparseBuilder()
    rows = _Rows(gt[["x", "y", "w", "h"]].to_numpy(float), gt["track_id"].to_numpy(), gt["ignore"].to_numpy(bool),
                 gt["ignore_rule"].to_numpy(object), tracks[["x", "y", "w", "h"]].to_numpy(float),
                 tracks[["est_x", "est_y"]].to_numpy(float), tracks["track_id"].to_numpy())
    pairs = FramePairs(gt["frame"].to_numpy(), tracks["frame"].to_numpy(), rows.g_boxes, rows.t_boxes,
                       rows.t_points, rule, width, gt["angle_deg"].to_numpy(float))
    count, mg, mt, d = _score_blocks(pairs, rows, out, acc, hota, scorer, width, identities,
                                     with_rows=geometry is not None)
    del pairs  # its pair scores and gates
    g_boxes, t_boxes, t_points = rows.g_boxes, rows.t_boxes, rows.t_points
    del rows
    if len(d):
        out.position_sum_px, out.position_pairs = float(d.sum()), len(d)
        if geometry is not None:
            gb, tb, tp = g_boxes[mg], t_boxes[mt], t_points[mt]
            half_h = np.where(np.isfinite(tb[:, 3]), tb[:, 3], gb[:, 3]) / 2.0
            out.position_sum_m, out.position_pairs_m = _ground_error(
                geometry, np.column_stack([gb[:, 0] + gb[:, 2] / 2.0, gb[:, 1] + gb[:, 3]]),
                np.column_stack([tp[:, 0], tp[:, 1] + half_h]))
    if identities:
        out.clear = acc.counts()
        del acc, g_boxes, t_boxes, t_points, mg, mt, d
        out.hota = hota_sparse(hota.frames(count))
    return out


@dataclass(frozen=True)
class _Rows:
    """The columns of the ground-truth and track tables that scoring a frame reads."""

    g_boxes: np.ndarray
    g_ids: np.ndarray
    g_ignore: np.ndarray
    g_rule: np.ndarray
    t_boxes: np.ndarray
    t_points: np.ndarray
    t_ids: np.ndarray


def _score_blocks(pairs: FramePairs, rows: _Rows, out: TrackingCounts, acc: ClearAccumulator, hota: _SparseBuilder,
                  scorer: PairScorer, width: float | None, identities: bool, *, with_rows: bool
                  ) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Match every frame, block by block, into ``acc`` (CLEAR) and ``hota``.

    Returns the number of frames and the matched pairs, frame by frame: ground-truth rows, track rows (both empty
    unless ``with_rows``) and their centre distances (px).
    """
    g_boxes, g_ids, g_ignore, g_rule = rows.g_boxes, rows.g_ids, rows.g_ignore, rows.g_rule
    t_boxes, t_ids = rows.t_boxes, rows.t_ids
    # matched (frame, gt row, track row, px) pieces, put in frame order at the end
    none = np.empty(0, np.int64)
    matched: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = [(none.astype(np.int32), none, none,
                                                                             np.empty(0))]
    base = 0  # position of the block's first frame among all frames
    for block in pairs.blocks():
        frames_here = len(block.frames)
        k, gi, pj, flat = block.valid_pairs()
        plain = (np.zeros(frames_here, dtype=bool) if out.annotated_only
                 else _plain_frames(block, k, gi, pj, g_ignore, g_ids if identities else None, t_ids))
        easy = plain[k]
        matched.append(((k[easy] + base).astype(np.int32), gi[easy] if with_rows else none,
                        pj[easy] if with_rows else none, block.scores.distance_px[flat[easy]]))
        if identities:
            distances = scorer.distances(block.scores)
            # a frame without ignored objects is scored whole (nothing is removed from it): its HOTA entries and
            # CLEAR distances are those of the block's arrays, competing pairs or not
            whole = (np.zeros(frames_here, dtype=bool) if out.annotated_only
                     else ~_with_ignored(block, g_ignore))
            hota.add_frames(block, whole, base, g_ids, t_ids, g_boxes, scorer)
        slow = np.flatnonzero(~plain)
        run_start = 0
        for j in [*slow.tolist(), frames_here]:
            if identities and j > run_start:  # the plain frames run_start .. j - 1
                g0 = int(block.gt_start[run_start])
                g1 = int(block.gt_start[j - 1] + block.gt_count[j - 1])
                a, b = np.searchsorted(k, [run_start, j])
                sel = np.flatnonzero(easy[a:b]) + a
                acc.update_unique(g_ids[g0:g1], int(block.pred_count[run_start:j].sum()), k[sel], gi[sel] - g0,
                                  t_ids[pj[sel]], distances[flat[sel]])
            run_start = j + 1
            if j == frames_here:
                break
            f, gs, ts, sc = block.frame(j)
            fm = match_frame(sc, g_ignore[gs], g_rule[gs])
            if len(fm.gt_rows):
                matched.append((np.full(len(fm.gt_rows), base + j, np.int32), fm.gt_rows + gs.start if with_rows else none,
                                fm.pred_cols + ts.start if with_rows else none,
                                sc.distance_px[fm.gt_rows, fm.pred_cols]))
            if not identities:
                continue
            keep_g, keep_t = ~g_ignore[gs], ~fm.removed
            if out.annotated_only:
                outside = keep_t & ~_overlaps_annotation(g_boxes[gs], t_boxes[ts], sc, width)
                out.dropped_predictions += int(outside.sum())
                keep_t = keep_t & ~outside
            if whole[j]:
                shape = (gs.stop - gs.start, ts.stop - ts.start)
                acc.update(f, g_ids[gs], t_ids[ts],
                           distances[int(block.offsets[j]):int(block.offsets[j + 1])].reshape(shape))
                continue
            kept = sc if keep_g.all() and keep_t.all() else sc.subset(keep_g, keep_t)
            gid, tid = g_ids[gs][keep_g], t_ids[ts][keep_t]
            acc.update(f, gid, tid, scorer.distances(kept))
            hota.add_frame(base + j, HotaFrame(gid, tid, scorer.similarity(kept, g_boxes[gs][keep_g])))
        base += frames_here
    order = np.argsort(np.concatenate([m[0] for m in matched]), kind="stable")  # frame by frame, as matched
    d = np.concatenate([m[3] for m in matched])[order]
    if not with_rows:
        return base, np.empty(0, np.int64), np.empty(0, np.int64), d
    mg, mt = (np.concatenate([m[i] for m in matched])[order] for i in (1, 2))
    return base, mg, mt, d


def _overlaps_annotation(gt_boxes: np.ndarray, track_boxes: np.ndarray, scores: PairScores,
                         width: float | None) -> np.ndarray:
    """Per track of one frame: its box intersects an annotated box, or its point lies inside one (seam-aware)."""
    if len(gt_boxes) == 0:
        return np.zeros(len(track_boxes), dtype=bool)
    inter = box_iou(gt_boxes[:, None, :], track_boxes[None, :, :], width) > 0.0
    overlaps: np.ndarray = (inter | scores.inside | scores.valid).any(axis=0)
    return overlaps


def _ground_error(geometry: GroundModel, gt_bottoms: np.ndarray, track_bottoms: np.ndarray) -> tuple[float, int]:
    """Sum and count of ground-plane distances (m) between paired bottom centres (pixel-centre convention)."""
    gx, gz = geometry.pixel_to_ground(gt_bottoms[:, 0] - 0.5, gt_bottoms[:, 1] - 0.5)
    tx, tz = geometry.pixel_to_ground(track_bottoms[:, 0] - 0.5, track_bottoms[:, 1] - 0.5)
    err = np.hypot(np.asarray(gx) - np.asarray(tx), np.asarray(gz) - np.asarray(tz))
    ok = np.isfinite(err)
    return float(err[ok].sum()), int(ok.sum())


def _plain_frames(block: PairBlock, k: np.ndarray, gi: np.ndarray, pj: np.ndarray, g_ignore: np.ndarray,
                  g_ids: np.ndarray | None, t_ids: np.ndarray) -> np.ndarray:
    """Per frame of a block: no two valid pairs compete, no object is ignored and (with ``g_ids``) no id is twice.

    In such a frame the valid pairs are the match (:func:`~omnibench.evaluation.matching.match_frame`) and the
    CLEAR matches (:meth:`~omnibench.evaluation.clear.ClearAccumulator.update_unique`).
    """
    count = len(block.frames)
    plain = ~competing_frames(k, gi, pj, count)
    g0, p0 = int(block.gt_start[0]), int(block.pred_start[0])
    g1, p1 = g0 + int(block.gt_count.sum()), p0 + int(block.pred_count.sum())
    g_frame = np.repeat(np.arange(count), block.gt_count)
    plain[g_frame[g_ignore[g0:g1]]] = False
    if g_ids is not None:
        for ids, frame in ((g_ids[g0:g1], g_frame), (t_ids[p0:p1], np.repeat(np.arange(count), block.pred_count))):
            order = np.lexsort((ids, frame))
            twice = (ids[order][1:] == ids[order][:-1]) & (frame[order][1:] == frame[order][:-1])
            plain[frame[order][1:][twice]] = False
    return plain


def _with_ignored(block: PairBlock, g_ignore: np.ndarray) -> np.ndarray:
    """Per frame of a block: some of its ground truth is ignored."""
    g0 = int(block.gt_start[0])
    out = np.zeros(len(block.frames), dtype=bool)
    out[np.repeat(np.arange(len(block.frames)), block.gt_count)[g_ignore[g0:g0 + int(block.gt_count.sum())]]] = True
    return out


class _SparseBuilder:
    """The HOTA frames of a sequence, collected block by block in any order (:class:`SparseFrames`)."""

    def __init__(self) -> None:
        self._ids: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {"gt": [], "tr": []}
        self._entries: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []

    def add_frames(self, block: PairBlock, plain: np.ndarray, base: int, g_ids: np.ndarray, t_ids: np.ndarray,
                   g_boxes: np.ndarray, scorer: PairScorer) -> None:
        """The frames of a block where ``plain``, whole (frame ``j`` of the block is frame ``base + j``)."""
        count = len(block.frames)
        for key, start, n, ids in (("gt", block.gt_start, block.gt_count, g_ids),
                                   ("tr", block.pred_start, block.pred_count, t_ids)):
            frame = np.repeat(np.arange(count), n)
            rows = np.arange(int(start[0]), int(start[0]) + len(frame))
            keep = plain[frame]
            self._ids[key].append(((frame[keep] + base).astype(np.int32), ids[rows[keep]]))
        # only the scored pairs can be similar: the others have the scores of an impossible pair (IoU 0, distance
        # inf), whose similarity is 0
        sc = block.scores
        cand = sc.distance_px != np.inf
        if sc.iou is not None:
            cand |= sc.iou != 0
        flat = np.flatnonzero(cand)
        frame = np.searchsorted(block.offsets, flat, side="right") - 1
        keep = plain[frame]
        flat, frame = flat[keep], frame[keep]
        local = flat - block.offsets[frame]
        m = block.pred_count[frame]
        row, col = local // m, local % m
        picked = PairScores(sc.valid[flat], sc.cost[flat], sc.distance_px[flat],
                            None if sc.iou is None else sc.iou[flat], sc.inside[flat])
        sim = scorer.similarity(picked.block(slice(None), (len(flat), 1)), g_boxes[block.gt_start[frame] + row])
        sim = sim.reshape(-1)
        nz = np.flatnonzero(sim != 0)
        self._entries.append(((frame[nz] + base).astype(np.int32), row[nz].astype(np.int32), col[nz].astype(np.int32),
                              sim[nz]))

    def add_frame(self, position: int, frame: HotaFrame) -> None:
        """One frame scored on its own."""
        self._ids["gt"].append((np.full(len(frame.gt_ids), position, np.int32), np.asarray(frame.gt_ids)))
        self._ids["tr"].append((np.full(len(frame.tracker_ids), position, np.int32), np.asarray(frame.tracker_ids)))
        rows, cols, values = frame.entries()
        self._entries.append((np.full(len(values), position, np.int32), rows, cols, values))

    def frames(self, count: int) -> SparseFrames:
        """The ``count`` frames collected, in frame order."""
        def ordered(parts: Sequence[tuple[np.ndarray, ...]], dtypes: tuple[type, ...]) -> tuple[np.ndarray, ...]:
            if not parts:
                return (np.zeros(count + 1, np.int64), *(np.empty(0, d) for d in dtypes))
            position = np.concatenate([p[0] for p in parts])
            order = np.argsort(position, kind="stable")
            offsets = np.concatenate([[0], np.cumsum(np.bincount(position, minlength=count))]).astype(np.int64)
            return (offsets, *(np.concatenate([p[i + 1] for p in parts]).astype(d, copy=False)[order]
                               for i, d in enumerate(dtypes)))

        g_off, g = ordered(self._ids["gt"], (np.int64,))
        t_off, t = ordered(self._ids["tr"], (np.int64,))
        e_off, rows, cols, values = ordered(self._entries, (np.int32, np.int32, np.float64))
        self._ids, self._entries = {"gt": [], "tr": []}, []
        return SparseFrames(g, g_off, t, t_off, rows, cols, values, e_off)
