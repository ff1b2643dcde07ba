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


def hota_sequence(frames: Sequence[HotaFrame]) -> HotaCounts:
    """HOTA counts of one sequence (ids may be any integers; they are re-indexed here).

    (gt id, tracker id) pairs are kept sparse (only pairs that ever have a positive
    similarity), so memory grows with the pairs that occur, not with the product of
    the id counts of a long clip.
    """
    from omnibench.evaluation.lsap import linear_sum_assignment

    n_gt = sum(len(f.gt_ids) for f in frames)
    n_tr = sum(len(f.tracker_ids) for f in frames)
    res = HotaCounts()
    if n_tr == 0:
        res.fn[:] = n_gt
        return res
    if n_gt == 0:
        res.fp[:] = n_tr
        return res
    gt_values, gt_index = _reindex([f.gt_ids for f in frames])
    tr_values, tr_index = _reindex([f.tracker_ids for f in frames])
    n_t = len(tr_values)
    gt_count = np.bincount(np.concatenate(gt_index), minlength=len(gt_values)).astype(float)
    tr_count = np.bincount(np.concatenate(tr_index), minlength=n_t).astype(float)
    # pass 1: soft IoU of every frame, summed per (gt id, tracker id) pair
    keys, values = [], []
    for f, g, t in zip(frames, gt_index, tr_index, strict=True):
        s = f.similarity
        if s.size == 0:
            continue
        denom = s.sum(0)[None, :] + s.sum(1)[:, None] - s
        ok = (denom > _EPS) & (s > 0)
        i, j = np.nonzero(ok)
        keys.append(g[i] * n_t + t[j])
        values.append(s[i, j] / denom[i, j])
    pair_keys, inverse = np.unique(np.concatenate(keys) if keys else np.empty(0, np.int64), return_inverse=True)
    potential = np.bincount(inverse, weights=np.concatenate(values) if values else None, minlength=len(pair_keys))
    pair_g, pair_t = pair_keys // n_t, pair_keys % n_t
    alignment = potential / (gt_count[pair_g] + tr_count[pair_t] - potential)
    # pass 2: per frame, Hungarian assignment on alignment x similarity, then the thresholds
    matched_pairs, matched_ok = [], []
    loc = np.zeros(len(ALPHAS))
    for f, g, t in zip(frames, gt_index, tr_index, strict=True):
        if len(g) == 0:
            res.fp += len(t)
            continue
        if len(t) == 0:
            res.fn += len(g)
            continue
        s = f.similarity
        frame_keys = g[:, None] * n_t + t[None, :]
        pos = np.minimum(np.searchsorted(pair_keys, frame_keys), max(len(pair_keys) - 1, 0))
        a = np.where(pair_keys[pos] == frame_keys, alignment[pos], 0.0) if len(pair_keys) else np.zeros_like(s)
        rows, cols = linear_sum_assignment(-(a * s))
        sims = s[rows, cols]
        ok = sims[None, :] >= ALPHAS[:, None] - _EPS  # (alphas, pairs)
        n = ok.sum(axis=1)
        res.tp += n
        res.fn += len(g) - n
        res.fp += len(t) - n
        loc += (ok * sims[None, :]).sum(axis=1)
        matched_pairs.append(frame_keys[rows, cols])
        matched_ok.append(ok)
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


def _reindex(id_lists: list[np.ndarray]) -> tuple[np.ndarray, list[np.ndarray]]:
    flat = np.concatenate([np.asarray(a, dtype=np.int64) for a in id_lists]) if id_lists else np.empty(0, np.int64)
    values, inverse = np.unique(flat, return_inverse=True)
    splits = np.cumsum([len(a) for a in id_lists])[:-1]
    return values, np.split(inverse, splits)
