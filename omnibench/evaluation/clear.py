"""CLEAR-MOT and identity metrics from our own distance matrices (``docs/metrics.md``).

Bernardin & Stiefelhagen 2008 (CLEAR-MOT) and Ristani et al. 2016 (IDF1), computed with
the event rules of motmetrics 1.4.0's ``MOTAccumulator`` (the parity tests check every
count against motmetrics and MOTA/IDF1 against TrackEval):

1. per frame, a ground-truth object keeps the track it was last matched to (in the
   previous frame or before it was missed) when that track is present and still within
   the matching distance (objects in input order);
2. the remaining pairs are assigned by Hungarian assignment on the distances (most
   matches first, then least total distance); a match to another track than the
   object's last one is an identity switch;
3. unmatched objects are misses, unmatched tracks false positives.

TrackEval's CLEAR favours only the previous frame's matches and maximises the summed
similarity in one assignment, so its switch and match counts can differ in rare cases
(``docs/metrics.md``, Tracking; ``tests/evaluation/test_clear_switch_rule.py``).

Fragmentations count, per object, the changes from tracked to missed between its first
and last tracked frame; an object is mostly tracked when tracked in >= 80 % of its
frames, mostly lost below 20 %. IDF1 takes the one-to-one assignment of object ids to
track ids maximising the frames in which they are within the matching distance.

motmetrics itself is not used at run time: its accumulator logs every event in pandas
and its global id assignment builds a dense (objects + tracks)^2 matrix, which took
about 21 s on the 3600-frame, 20-object benchmark run (budget 3.6 s).

Distances are ``1 - IoU`` for the ``iou`` rule (MOTP reported as the mean IoU) and pixel
centre distances for the centre rules (MOTP is the mean pixel distance, not its
square). Counts sum across sequences (TrackEval's ``combine_sequences``).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass

import numpy as np

from omnibench.evaluation.matching import unique_pairs

#: Cost of pairs that may not match (larger than any frame's total distance).
_INVALID = 1e12



@dataclass
class ClearCounts:
    """Summable CLEAR-MOT and identity counts of one or more sequences.

    Parameters
    ----------
    gt, predictions, matches, fp, fn, idsw, frag : int
        Ground-truth instances, predicted instances, matches (identity switches
        included, TrackEval's ``CLR_TP``), false positives, misses, identity switches
        and fragmentations.
    mt, pt, ml, objects : int
        Mostly tracked (>= 80 %), partially tracked, mostly lost (< 20 %) and unique objects.
    idtp, idfp, idfn : int
        Identity true positives, false positives and false negatives (global id assignment).
    distance_sum : float
        Sum of the matched distances (``1 - IoU`` or pixels).
    iou_distances : bool
        True if the distances are ``1 - IoU``.
    """

    gt: int = 0
    predictions: int = 0
    matches: int = 0
    fp: int = 0
    fn: int = 0
    idsw: int = 0
    frag: int = 0
    mt: int = 0
    pt: int = 0
    ml: int = 0
    objects: int = 0
    idtp: int = 0
    idfp: int = 0
    idfn: int = 0
    distance_sum: float = 0.0
    iou_distances: bool = True

    def __add__(self, other: ClearCounts) -> ClearCounts:
        values = {k: getattr(self, k) + getattr(other, k) for k in self.__dataclass_fields__ if k != "iou_distances"}
        return ClearCounts(**values, iou_distances=self.iou_distances)

    def summary(self) -> dict[str, float | int | str]:
        """MOTA, MOTP (``motp_unit`` iou or px), IDF1, IDP, IDR, recall, precision and the counts."""
        mean_distance = _ratio(self.distance_sum, self.matches)
        out: dict[str, float | int | str] = {
            "mota": 1.0 - (self.fn + self.fp + self.idsw) / self.gt if self.gt else float("nan"),
            "motp": (1.0 - mean_distance) if self.iou_distances else mean_distance,
            "motp_unit": "iou" if self.iou_distances else "px",
            "idf1": _ratio(2 * self.idtp, 2 * self.idtp + self.idfp + self.idfn),
            "idp": _ratio(self.idtp, self.idtp + self.idfp),
            "idr": _ratio(self.idtp, self.idtp + self.idfn),
            "recall": _ratio(self.matches, self.gt),
            "precision": _ratio(self.matches, self.matches + self.fp),
            "switch_ratio": _ratio(self.idsw, self.matches),
        }
        out.update({k: v for k, v in asdict(self).items() if k not in ("distance_sum", "iou_distances")})
        return out


def _ratio(a: float, b: float) -> float:
    return a / b if b else float("nan")


class ClearAccumulator:
    """Accumulates one sequence frame by frame (module docstring for the rules).

    Parameters
    ----------
    iou_distances : bool
        True when the distances given to :meth:`update` are ``1 - IoU``.
    """

    def __init__(self, iou_distances: bool) -> None:
        self._iou = iou_distances
        self._last: dict[int, int] = {}  # object id -> track id it was last matched to
        self._gt_ids: list[np.ndarray] = []  # per frame, for fragmentation and MT/PT/ML
        self._tracked: list[np.ndarray] = []
        self._pair_gt: list[np.ndarray] = []  # valid (object, track) co-occurrences for IDF1
        self._pair_tr: list[np.ndarray] = []
        self._predictions = 0
        self._matches = 0
        self._switches = 0
        self._distance_sum = 0.0

    def update(self, frame: int, gt_ids: np.ndarray, track_ids: np.ndarray, distances: np.ndarray) -> None:
        """One frame: ``distances[i, j]`` between object ``gt_ids[i]`` and track ``track_ids[j]``, NaN = may not match.

        ``frame`` must increase from call to call.
        """
        from omnibench.evaluation.lsap import linear_sum_assignment

        gid = np.asarray(gt_ids, dtype=np.int64)
        tid = np.asarray(track_ids, dtype=np.int64)
        d = np.asarray(distances, dtype=float).reshape(len(gid), len(tid))
        finite = np.isfinite(d)
        tracked = np.zeros(len(gid), dtype=bool)
        self._predictions += len(tid)
        if finite.any():
            vi, vj = np.nonzero(finite)
            self._pair_gt.append(gid[vi])
            self._pair_tr.append(tid[vj])
            used_t = np.zeros(len(tid), dtype=bool)
            # 1. keep established correspondences: an object keeps the track it was last matched to when that track
            # is here and may match it; of objects last matched to the same track, the first in order takes it
            last = self._last
            known = np.fromiter((o in last for o in gid.tolist()), dtype=bool, count=len(gid))
            if known.any():
                rows = np.flatnonzero(known)
                prev = np.fromiter((last[o] for o in gid[rows].tolist()), dtype=np.int64, count=len(rows))
                order = np.argsort(tid, kind="stable")
                pos = np.searchsorted(tid[order], prev, side="right") - 1  # the last column of an id, as a dict's
                here = (pos >= 0) & (tid[order][np.maximum(pos, 0)] == prev)
                pos = np.maximum(pos, 0)
                rows, cols = rows[here], order[pos[here]]
                ok = finite[rows, cols]
                rows, cols = rows[ok], cols[ok]
                if len(cols) > 1 and len(set(cols.tolist())) < len(cols):
                    _, first = np.unique(cols, return_index=True)
                    keep = np.sort(first)
                    rows, cols = rows[keep], cols[keep]
                tracked[rows] = used_t[cols] = True
                self._matches += len(rows)
                for v in d[rows, cols].tolist():  # summed in object order, as one at a time
                    self._distance_sum += v
            free = finite & ~tracked[:, None] & ~used_t[None, :]
            if free.any():  # 2. Hungarian assignment of the rest (the free pairs themselves when none competes)
                single = unique_pairs(free)
                if single is None:
                    rows, cols = linear_sum_assignment(np.where(free, d, _INVALID))
                    ok = free[rows, cols]
                    rows, cols = rows[ok], cols[ok]
                else:
                    rows, cols = single
                for i, j in zip(rows.tolist(), cols.tolist(), strict=True):
                    o, t = int(gid[i]), int(tid[j])
                    if o in self._last and self._last[o] != t:
                        self._switches += 1
                    self._last[o] = t
                    tracked[i] = True
                    self._matches += 1
                    self._distance_sum += float(d[i, j])
        self._gt_ids.append(gid)
        self._tracked.append(tracked)

    def update_unique(self, gt_ids: np.ndarray, predictions: int, pair_frame: np.ndarray, pair_row: np.ndarray,
                      pair_track: np.ndarray, pair_distance: np.ndarray) -> None:
        """A run of consecutive frames in none of which two pairs compete: the counts of :meth:`update` on each.

        In such a frame every pair within the matching distance is a match whatever the earlier frames matched, so
        a run is added at once; ids must be unique within a frame, and frames come after those already added.

        Parameters
        ----------
        gt_ids : ndarray of int
            The objects of the run's frames, frame after frame.
        predictions : int
            Number of track boxes in the run's frames.
        pair_frame, pair_row : ndarray of int
            Per pair within the matching distance, its frame (non-decreasing) and its object (index into ``gt_ids``,
            increasing within a frame).
        pair_track, pair_distance : ndarray
            Its track id and distance.
        """
        gid = np.asarray(gt_ids, dtype=np.int64)
        tracked = np.zeros(len(gid), dtype=bool)
        tracked[pair_row] = True
        self._predictions += int(predictions)
        if len(pair_row):
            o, t = gid[pair_row], np.asarray(pair_track, dtype=np.int64)
            self._pair_gt.append(o)
            self._pair_tr.append(t)
            # the track each pair's object was last matched to: its pair in an earlier frame of the run, else the
            # one it kept from the frames added before
            order = np.argsort(o, kind="stable")
            so, st = o[order], t[order]
            first = np.empty(len(so), dtype=bool)
            first[0], first[1:] = True, so[1:] != so[:-1]
            last = self._last
            starts = so[first].tolist()
            prev_sorted = np.empty(len(st), dtype=np.int64)
            prev_sorted[0], prev_sorted[1:] = 0, st[:-1]
            has_sorted = np.ones(len(o), dtype=bool)
            has_sorted[first] = np.fromiter((x in last for x in starts), dtype=bool, count=len(starts))
            prev_sorted[first] = np.fromiter((last.get(x, 0) for x in starts), dtype=np.int64, count=len(starts))
            prev, has = np.empty_like(prev_sorted), np.empty_like(has_sorted)
            prev[order], has[order] = prev_sorted, has_sorted
            kept = has & (prev == t)  # rule 1; the others are rule 2's matches, switches where the track changed
            self._switches += int((has & ~kept).sum())
            self._matches += len(o)
            # summed in the order update adds them: per frame, the kept correspondences, then the new matches
            seq = np.lexsort((pair_row, ~kept, pair_frame))
            d = np.asarray(pair_distance, dtype=float)[seq]
            self._distance_sum = float(np.cumsum(np.concatenate([[self._distance_sum], d]))[-1])
            final = order[np.concatenate([first[1:], [True]])]  # the last pair of each object
            last.update(zip(o[final].tolist(), t[final].tolist(), strict=True))
        self._gt_ids.append(gid)
        self._tracked.append(tracked)

    def counts(self) -> ClearCounts:
        """The counts of everything added so far."""
        gid = np.concatenate(self._gt_ids) if self._gt_ids else np.empty(0, np.int64)
        tracked = np.concatenate(self._tracked) if self._tracked else np.empty(0, bool)
        n_gt = len(gid)
        objects, inverse = np.unique(gid, return_inverse=True)
        frequency = np.bincount(inverse, minlength=len(objects))
        ratio = np.bincount(inverse, weights=tracked, minlength=len(objects)) / np.maximum(frequency, 1)
        idtp = self._identity_tp()
        return ClearCounts(
            gt=n_gt, predictions=self._predictions, matches=self._matches, fp=self._predictions - self._matches,
            fn=n_gt - self._matches, idsw=self._switches, frag=_fragmentations(inverse, tracked),
            mt=int((ratio >= 0.8).sum()), pt=int(((ratio >= 0.2) & (ratio < 0.8)).sum()), ml=int((ratio < 0.2).sum()),
            objects=len(objects), idtp=idtp, idfp=self._predictions - idtp, idfn=n_gt - idtp,
            distance_sum=self._distance_sum, iou_distances=self._iou)

    def _identity_tp(self) -> int:
        """IDTP of the best one-to-one object-id to track-id assignment.

        The co-occurrence graph is split into connected components and each is
        assigned on its own (same optimum, small problems even on long clips).
        """
        from omnibench.evaluation.lsap import linear_sum_assignment

        if not self._pair_gt:
            return 0
        g = np.concatenate(self._pair_gt)
        t = np.concatenate(self._pair_tr)
        gu, gi = np.unique(g, return_inverse=True)
        tu, ti = np.unique(t, return_inverse=True)
        ng, nt = len(gu), len(tu)
        pair, count = np.unique(gi.astype(np.int64) * nt + ti, return_counts=True)  # co-occurrences per pair
        pg, pt = pair // nt, pair % nt
        label = _components(pg, pt, ng, nt)
        local_g, local_t = _rank_within(label[:ng]), _rank_within(label[ng:])  # row / column within a component
        comp = label[pg]
        by_comp = np.argsort(comp, kind="stable")
        bounds = np.flatnonzero(np.r_[True, comp[by_comp][1:] != comp[by_comp][:-1], True])
        total = 0
        for a, b in zip(bounds[:-1].tolist(), bounds[1:].tolist(), strict=True):
            sel = by_comp[a:b]
            if b - a == 1:
                total += int(count[sel[0]])
                continue
            rows, cols = local_g[pg[sel]], local_t[pt[sel]]
            block = np.zeros((int(rows.max()) + 1, int(cols.max()) + 1))
            block[rows, cols] = count[sel]
            r, c = linear_sum_assignment(-block)
            total += int(block[r, c].sum())
        return total


def _rank_within(labels: np.ndarray) -> np.ndarray:
    """Each element's number among the elements of its label, in the order they come."""
    if len(labels) == 0:
        return np.empty(0, dtype=np.int64)
    order = np.argsort(labels, kind="stable")
    first = np.r_[True, labels[order][1:] != labels[order][:-1]]
    start = np.maximum.accumulate(np.where(first, np.arange(len(order)), 0))
    rank = np.empty(len(labels), dtype=np.int64)
    rank[order] = np.arange(len(order)) - start
    return rank


def _components(a: np.ndarray, b: np.ndarray, n_a: int, n_b: int) -> np.ndarray:
    """Connected component of each node of the bipartite graph with edges ``(a[k], b[k])``.

    Nodes ``0 .. n_a - 1`` are the ``a`` side, ``n_a .. n_a + n_b - 1`` the ``b`` side; a component's label is its
    smallest node. Labels are lowered along the edges, then followed to their own label, until no edge joins two
    labels.
    """
    label = np.arange(n_a + n_b)
    u, v = np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64) + n_a
    while True:
        low = np.minimum(label[u], label[v])
        new = label.copy()
        np.minimum.at(new, u, low)
        np.minimum.at(new, v, low)
        new = new[new]
        if np.array_equal(new, label):
            return label
        label = new


def _fragmentations(objects: np.ndarray, tracked: np.ndarray) -> int:
    """Tracked-to-missed changes of each object between its first and last tracked instance.

    ``objects`` gives the object of each instance, instances in frame order.
    """
    if len(objects) == 0:
        return 0
    order = np.argsort(objects, kind="stable")
    obj, trk = objects[order], tracked[order].astype(np.int8)
    same = obj[1:] == obj[:-1]
    to_missed = same & (trk[:-1] == 1) & (trk[1:] == 0)
    # a change counts only if the object is tracked again later (it lies before its last tracked instance)
    last_tracked = np.full(obj.max() + 1, -1)
    idx = np.flatnonzero(trk)
    np.maximum.at(last_tracked, obj[idx], idx)
    change_at = np.flatnonzero(to_missed) + 1
    return int((change_at < last_tracked[obj[change_at]]).sum())


def combine(parts: Iterable[ClearCounts]) -> ClearCounts:
    """Sum the counts of several sequences."""
    parts = list(parts)
    out = ClearCounts(iou_distances=parts[0].iou_distances if parts else True)
    for p in parts:
        out = out + p
    return out
