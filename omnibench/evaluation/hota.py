"""HOTA, DetA and AssA (Luiten et al., IJCV 2021; ``docs/metrics.md``, tracking).

An implementation of the published definition that reproduces TrackEval's
``trackeval.metrics.HOTA`` (checked to 1e-6 by the parity tests):

* per frame, each similarity ``S`` is turned into a soft IoU
  ``S / (row sum + column sum - S)`` and accumulated per (gt id, tracker id) pair;
  with the id counts this gives the global alignment score ``A``;
* per frame, pairs are assigned by Hungarian assignment maximising ``A * S``; at each
  localisation threshold ``alpha`` in ``0.05, 0.10, ..., 0.95`` the pairs with
  ``S >= alpha`` are true positives;
* ``DetA = TP / (TP + FN + FP)``, ``AssA = (1/TP) sum_c |TPA(c)| / (|TPA(c)| + |FNA(c)| + |FPA(c)|)``,
  ``HOTA_alpha = sqrt(DetA * AssA)``, and HOTA is the mean over the 19 thresholds.

Sequences combine as TrackEval does: TP, FN, FP are summed; AssA, AssRe, AssPr and LocA
are averaged weighted by TP.

Where TrackEval answers a number for nothing (0 for every score of an empty sequence, LocA 1 with no true
positive), the summary has None instead: every key when no annotated object and no track box was scored
(:data:`NOTHING_SCORED`), AssA, AssRe, AssPr and LocA when no pair matched at any threshold (:data:`NO_MATCH`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

NOTHING_SCORED = "nothing scored: no annotated object and no track box in the scored frames"
"""Why every HOTA number is absent."""

NO_MATCH = "no track box matched an annotated object at any localisation threshold"
"""Why AssA, AssRe, AssPr and LocA are absent while HOTA and DetA are 0."""

#: The summary keys that need a true positive.
ASSOCIATION_KEYS = ("assa", "assre", "asspr", "loca")

#: The 19 localisation thresholds.
ALPHAS = np.arange(0.05, 0.99, 0.05)
_EPS = np.finfo(float).eps


class HotaFrame:
    """One frame: ground-truth ids (rows), tracker ids (columns), similarity in ``[0, 1]``.

    The similarity is held sparse (its positive entries and the matrix shape): a frame's boxes
    overlap few others, so a long sequence keeps a small fraction of its dense matrices;
    :attr:`similarity` gives the dense matrix back, value for value.

    Parameters
    ----------
    gt_ids, tracker_ids : ndarray of int
        Ids of the rows and columns.
    similarity : ndarray, shape (len(gt_ids), len(tracker_ids))
        Similarity of every pair.
    """

    __slots__ = ("_cols", "_rows", "_values", "gt_ids", "tracker_ids")

    def __init__(self, gt_ids: np.ndarray, tracker_ids: np.ndarray, similarity: np.ndarray) -> None:
        self.gt_ids = np.asarray(gt_ids)
        self.tracker_ids = np.asarray(tracker_ids)
        s = np.asarray(similarity, dtype=float).reshape(len(self.gt_ids), len(self.tracker_ids))
        rows, cols = np.nonzero(s)
        self._rows, self._cols = rows.astype(np.int32), cols.astype(np.int32)
        self._values = s[rows, cols]

    def entries(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The non-zero similarities: ``(rows, cols, values)``, row-major."""
        return self._rows, self._cols, self._values

    @property
    def similarity(self) -> np.ndarray:
        """The dense ``(len(gt_ids), len(tracker_ids))`` similarity matrix."""
        out = np.zeros((len(self.gt_ids), len(self.tracker_ids)))
        out[self._rows, self._cols] = self._values
        return out


@dataclass
class HotaCounts:
    """Per-threshold counts of one sequence (or a combination), the state :func:`combine` sums.

    Parameters
    ----------
    tp, fn, fp : ndarray, shape (19,)
        Detection counts per threshold.
    ass_a, ass_re, ass_pr, loc_a : ndarray, shape (19,)
        Association accuracy, recall, precision and localisation accuracy per threshold.
    """

    tp: np.ndarray = field(default_factory=lambda: np.zeros(len(ALPHAS)))
    fn: np.ndarray = field(default_factory=lambda: np.zeros(len(ALPHAS)))
    fp: np.ndarray = field(default_factory=lambda: np.zeros(len(ALPHAS)))
    ass_a: np.ndarray = field(default_factory=lambda: np.zeros(len(ALPHAS)))
    ass_re: np.ndarray = field(default_factory=lambda: np.zeros(len(ALPHAS)))
    ass_pr: np.ndarray = field(default_factory=lambda: np.zeros(len(ALPHAS)))
    loc_a: np.ndarray = field(default_factory=lambda: np.ones(len(ALPHAS)))

    def summary(self) -> dict[str, float | None]:
        """HOTA, DetA, AssA, DetRe, DetPr, AssRe, AssPr, LocA (means over thresholds); None where undefined.

        Every value is None when nothing was scored, the association keys (:data:`ASSOCIATION_KEYS`) when no
        threshold has a true positive (module docstring).
        """
        det_re = self.tp / np.maximum(1.0, self.tp + self.fn)
        det_pr = self.tp / np.maximum(1.0, self.tp + self.fp)
        det_a = self.tp / np.maximum(1.0, self.tp + self.fn + self.fp)
        hota = np.sqrt(det_a * self.ass_a)
        out = {"hota": hota, "deta": det_a, "assa": self.ass_a, "detre": det_re, "detpr": det_pr,
               "assre": self.ass_re, "asspr": self.ass_pr, "loca": self.loc_a}
        if not (self.tp + self.fn + self.fp).any():
            return dict.fromkeys(out)
        values: dict[str, float | None] = {k: float(np.mean(v)) for k, v in out.items()}
        if not self.tp.any():
            values.update(dict.fromkeys(ASSOCIATION_KEYS))
        return values


def absence_reason(summary: dict[str, float | None]) -> str | None:
    """Why some numbers of a HOTA :meth:`HotaCounts.summary` are None (None when none is)."""
    if summary.get("hota") is None and summary:
        return NOTHING_SCORED
    if any(summary.get(k) is None for k in ASSOCIATION_KEYS if k in summary):
        return NO_MATCH
    return None


@dataclass(frozen=True)
class SparseFrames:
    """The frames of a sequence for :func:`hota_sparse`, flat: ids and positive similarities, frame after frame.

    Frame ``f`` has the ground-truth ids ``gt_ids[gt_offsets[f]:gt_offsets[f + 1]]`` (its rows), the tracker ids
    ``tracker_ids[tracker_offsets[f]:tracker_offsets[f + 1]]`` (its columns) and the non-zero similarities
    ``values[entry_offsets[f]:entry_offsets[f + 1]]`` at ``(rows, cols)`` within the frame, row-major, as
    :class:`HotaFrame` holds one frame.

    Parameters
    ----------
    gt_ids, gt_offsets : ndarray of int
        Ground-truth ids and the start of each frame's (and the end of the last).
    tracker_ids, tracker_offsets : ndarray of int
        Tracker ids and their frame starts.
    rows, cols, values, entry_offsets : ndarray
        Non-zero similarities (frame-local row and column) and their frame starts.
    """

    gt_ids: np.ndarray
    gt_offsets: np.ndarray
    tracker_ids: np.ndarray
    tracker_offsets: np.ndarray
    rows: np.ndarray
    cols: np.ndarray
    values: np.ndarray
    entry_offsets: np.ndarray

    @classmethod
    def of(cls, frames: Sequence[HotaFrame]) -> SparseFrames:
        """The flat form of :class:`HotaFrame` objects."""
        def flat(parts: list[np.ndarray], dtype: type) -> np.ndarray:
            return np.concatenate(parts).astype(dtype, copy=False) if parts else np.empty(0, dtype)

        def offsets(lengths: list[int]) -> np.ndarray:
            return np.concatenate([[0], np.cumsum(lengths, dtype=np.int64)]).astype(np.int64)

        return cls(flat([f.gt_ids for f in frames], np.int64), offsets([len(f.gt_ids) for f in frames]),
                   flat([f.tracker_ids for f in frames], np.int64), offsets([len(f.tracker_ids) for f in frames]),
                   flat([f._rows for f in frames], np.int32), flat([f._cols for f in frames], np.int32),
                   flat([f._values for f in frames], float), offsets([len(f._values) for f in frames]))


def hota_sequence(frames: Sequence[HotaFrame]) -> HotaCounts:
    """HOTA counts of one sequence (ids may be any integers; they are re-indexed here).

    (gt id, tracker id) pairs are kept sparse (only pairs that ever have a positive
    similarity), so memory grows with the pairs that occur, not with the product of
    the id counts of a long clip.
    """
    return hota_sparse(SparseFrames.of(frames))


def hota_sparse(frames: SparseFrames) -> HotaCounts:
    """HOTA counts of one sequence given flat (:class:`SparseFrames`); the numbers of :func:`hota_sequence`.

    The frames are scored in groups of one matrix shape, stacked: each frame's row and column sums, soft IoUs and
    threshold counts are those of its own matrix, value for value; only the assignment is solved frame by frame.
    Sums that depend on the order of their terms (the soft IoU per pair, the localisation) are taken in frame
    order.
    """
    from omnibench.evaluation.lsap import linear_sum_assignment

    n_gt, n_tr = int(frames.gt_offsets[-1]), int(frames.tracker_offsets[-1])
    res = HotaCounts()
    if n_tr == 0:
        res.fn[:] = n_gt
        return res
    if n_gt == 0:
        res.fp[:] = n_tr
        return res
    gt_values, gt_index = np.unique(frames.gt_ids, return_inverse=True)
    tr_values, tr_index = np.unique(frames.tracker_ids, return_inverse=True)
    n_t = len(tr_values)
    gt_count = np.bincount(gt_index, minlength=len(gt_values)).astype(float)
    tr_count = np.bincount(tr_index, minlength=n_t).astype(float)
    n, m = np.diff(frames.gt_offsets), np.diff(frames.tracker_offsets)
    res.fp += int(m[n == 0].sum())
    res.fn += int(n[(m == 0) & (n > 0)].sum())
    groups = _shape_groups(n, m)
    # pass 1: soft IoU of every frame, summed per (gt id, tracker id) pair in frame order
    key_parts, value_parts, frame_parts = [], [], []
    for (gn, gm), idx in groups:
        s, g, t, (q, i, j) = _stack(frames, idx, gn, gm, gt_index, tr_index)
        v = s[q, i, j]
        denom = s.sum(1)[q, j] + s.sum(2)[q, i] - v  # each frame's column sum + row sum - S, at its entries
        ok = (denom > _EPS) & (v > 0)
        q, i, j = q[ok], i[ok], j[ok]
        key_parts.append(g[q, i] * n_t + t[q, j])
        value_parts.append(v[ok] / denom[ok])
        frame_parts.append(idx[q])
    keys, values = _in_frame_order(frame_parts, key_parts, value_parts)
    pair_keys, inverse = np.unique(keys, return_inverse=True)
    potential = np.bincount(inverse, weights=values, minlength=len(pair_keys))
    pair_g, pair_t = pair_keys // n_t, pair_keys % n_t
    alignment = potential / (gt_count[pair_g] + tr_count[pair_t] - potential)
    # pass 2: per frame, Hungarian assignment on alignment x similarity, then the thresholds
    matched_pairs, matched_ok, loc_parts, loc_frames = [], [], [], []
    thresholds = (ALPHAS - _EPS)[None, :, None]
    for (gn, gm), idx in groups:
        s, g, t, (q, i, j) = _stack(frames, idx, gn, gm, gt_index, tr_index)
        # -(A * S): A is 0 off the pairs met in pass 1, and A * S is 0 where S is (-0.0 once negated)
        cost = np.full(s.shape, -0.0)
        entry_keys = g[q, i] * n_t + t[q, j]
        pos = np.minimum(np.searchsorted(pair_keys, entry_keys), max(len(pair_keys) - 1, 0))
        a = np.where(pair_keys[pos] == entry_keys, alignment[pos], 0.0) if len(pair_keys) else np.zeros(len(q))
        cost[q, i, j] = -(a * s[q, i, j])
        del a, pos, entry_keys
        k = min(gn, gm)
        rows, cols = np.empty((len(idx), k), np.int64), np.empty((len(idx), k), np.int64)
        for f in range(len(idx)):
            rows[f], cols[f] = linear_sum_assignment(cost[f])
        q = np.arange(len(idx))[:, None]
        sims = s[q, rows, cols]  # (frames, pairs)
        ok = sims[:, None, :] >= thresholds  # (frames, alphas, pairs)
        hits = ok.sum(axis=(0, 2))
        res.tp += hits
        res.fn += len(idx) * gn - hits
        res.fp += len(idx) * gm - hits
        loc_parts.append((ok * sims[:, None, :]).sum(axis=2))
        loc_frames.append(idx)
        matched_pairs.append((g[q, rows] * n_t + t[q, cols]).ravel())
        matched_ok.append(ok.transpose(1, 0, 2).reshape(len(ALPHAS), -1))
    loc = np.zeros(len(ALPHAS))
    if loc_parts:
        by_frame = np.concatenate(loc_parts)[np.argsort(np.concatenate(loc_frames), kind="stable")]
        loc = np.cumsum(np.vstack([loc, by_frame]), axis=0)[-1]  # frame after frame, as a running sum
    if matched_pairs:
        mk = np.concatenate(matched_pairs)
        mok = np.concatenate(matched_ok, axis=1)
        uk, inv = np.unique(mk, return_inverse=True)
        counts = np.stack([np.bincount(inv, weights=row, minlength=len(uk)) for row in mok])  # (alphas, pairs)
        gc, tc = gt_count[uk // n_t][None, :], tr_count[uk % n_t][None, :]
        tp = np.maximum(1.0, res.tp)
        res.ass_a = np.sum(counts * counts / np.maximum(1.0, gc + tc - counts), axis=1) / tp
        res.ass_re = np.sum(counts * counts / np.maximum(1.0, gc), axis=1) / tp
        res.ass_pr = np.sum(counts * counts / np.maximum(1.0, tc), axis=1) / tp
    res.loc_a = np.maximum(1e-10, loc) / np.maximum(1e-10, res.tp)
    return res


def _shape_groups(n: np.ndarray, m: np.ndarray) -> list[tuple[tuple[int, int], np.ndarray]]:
    """The frames with rows and columns, grouped by matrix shape: ``((n, m), frame indices ascending)``.

    A group has at most :data:`_STACK_FRAMES` frames (a shape's frames may make several groups).
    """
    both = np.flatnonzero((n > 0) & (m > 0))
    if len(both) == 0:
        return []
    shape = n[both].astype(np.int64) * (int(m.max()) + 1) + m[both]
    order = np.argsort(shape, kind="stable")
    starts = np.flatnonzero(np.r_[True, shape[order][1:] != shape[order][:-1]])
    out = []
    for a, b in zip(starts.tolist(), [*starts[1:].tolist(), len(order)], strict=True):
        for c in range(a, b, _STACK_FRAMES):
            idx = both[order[c:min(b, c + _STACK_FRAMES)]]
            out.append(((int(n[idx[0]]), int(m[idx[0]])), idx))
    return out


#: Most frames of one shape stacked at once (bounds the dense stacks' memory).
_STACK_FRAMES = 4096


def _stack(frames: SparseFrames, idx: np.ndarray, gn: int, gm: int, gt_index: np.ndarray,
           tr_index: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The dense similarities ``(len(idx), gn, gm)`` of frames ``idx``, their re-indexed row and column ids, and
    where the entries are (``(frame in the group, row, column)``, in frame order, row-major)."""
    g = gt_index[frames.gt_offsets[idx][:, None] + np.arange(gn)[None, :]]
    t = tr_index[frames.tracker_offsets[idx][:, None] + np.arange(gm)[None, :]]
    s = np.zeros((len(idx), gn, gm))
    start, stop = frames.entry_offsets[idx], frames.entry_offsets[idx + 1]
    count = stop - start
    total = int(count.sum())
    q = np.repeat(np.arange(len(idx)), count)
    e = np.repeat(start - np.concatenate([[0], np.cumsum(count)[:-1]]), count) + np.arange(total)
    i, j = frames.rows[e].astype(np.intp), frames.cols[e].astype(np.intp)
    s[q, i, j] = frames.values[e]
    return s, g, t, (q, i, j)


def _in_frame_order(frame_parts: list[np.ndarray], *parts: list[np.ndarray]) -> list[np.ndarray]:
    """Each list of ``parts`` concatenated and put in frame order (stable: a frame's own order is kept)."""
    if not frame_parts:
        return [np.empty(0, np.int64) if i == 0 else np.empty(0) for i in range(len(parts))]
    order = np.argsort(np.concatenate(frame_parts), kind="stable")
    return [np.concatenate(p)[order] for p in parts]


def combine(parts: Iterable[HotaCounts]) -> HotaCounts:
    """Combine sequences: sum TP/FN/FP, TP-weighted means of AssA, AssRe, AssPr and LocA."""
    parts = list(parts)
    out = HotaCounts()
    if not parts:
        return out
    out.tp = sum((p.tp for p in parts), np.zeros(len(ALPHAS)))
    out.fn = sum((p.fn for p in parts), np.zeros(len(ALPHAS)))
    out.fp = sum((p.fp for p in parts), np.zeros(len(ALPHAS)))
    for name in ("ass_a", "ass_re", "ass_pr"):
        setattr(out, name, sum(getattr(p, name) * p.tp for p in parts) / np.maximum(1.0, out.tp))
    out.loc_a = np.maximum(1e-10, sum(p.loc_a * p.tp for p in parts)) / np.maximum(1e-10, out.tp)
    return out
