"""CLEAR-MOT and identity metrics through motmetrics, fed with our own distance matrices (spec §7.3).

motmetrics 1.4.0's own ``iou_matrix`` is broken on numpy 2 (``np.asfarray``), so the
distance of every (ground truth, track) pair is computed here (seam-aware, by the
configured matching rule) and handed to ``MOTAccumulator.update`` with NaN for pairs
that may not match. Distances are ``1 - IoU`` for the ``iou`` rule (MOTP is reported as
the mean IoU, ``1 - motp``) and pixel centre distances for the centre rules (MOTP is
the mean pixel distance, not its square: motmetrics issue #161).

Per-sequence counts are kept so that a run combines by summing counts, never by
averaging rates (as TrackEval's ``combine_sequences``).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass

import motmetrics as mm
import numpy as np

_COUNT_METRICS = ("num_objects", "num_predictions", "num_detections", "num_false_positives", "num_misses",
                  "num_switches", "num_fragmentations", "mostly_tracked", "partially_tracked", "mostly_lost",
                  "num_unique_objects", "idtp", "idfp", "idfn", "motp")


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

    def summary(self) -> dict[str, float]:
        """MOTA, MOTP, IDF1, IDP, IDR, recall, precision and the counts."""
        mean_distance = self.distance_sum / self.matches if self.matches else float("nan")
        out = {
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
    """Feeds motmetrics frame by frame and reads the summable counts back.

    Parameters
    ----------
    iou_distances : bool
        True when the distances given to :meth:`update` are ``1 - IoU``.
    """

    def __init__(self, iou_distances: bool) -> None:
        self._acc = mm.MOTAccumulator(auto_id=False)
        self._iou = iou_distances
        self._frames = 0

    def update(self, frame: int, gt_ids: np.ndarray, track_ids: np.ndarray, distances: np.ndarray) -> None:
        """One frame: ``distances[i, j]`` between ground truth ``i`` and track ``j``, NaN = may not match."""
        self._acc.update(np.asarray(gt_ids).tolist(), np.asarray(track_ids).tolist(),
                         np.asarray(distances, dtype=float), frameid=int(frame))
        self._frames += 1

    def counts(self) -> ClearCounts:
        """The counts of everything added so far."""
        if self._frames == 0:
            return ClearCounts(iou_distances=self._iou)
        host = mm.metrics.create()
        row = host.compute(self._acc, metrics=list(_COUNT_METRICS), name="seq").iloc[0]
        matches = int(row["num_detections"])  # matches including switches (TrackEval CLR_TP)
        motp = float(row["motp"])
        return ClearCounts(
            gt=int(row["num_objects"]), predictions=int(row["num_predictions"]), matches=matches,
            fp=int(row["num_false_positives"]), fn=int(row["num_misses"]), idsw=int(row["num_switches"]),
            frag=int(row["num_fragmentations"]), mt=int(row["mostly_tracked"]), pt=int(row["partially_tracked"]),
            ml=int(row["mostly_lost"]), objects=int(row["num_unique_objects"]), idtp=int(row["idtp"]),
            idfp=int(row["idfp"]), idfn=int(row["idfn"]),
            distance_sum=motp * matches if matches else 0.0, iou_distances=self._iou)


def combine(parts: Iterable[ClearCounts]) -> ClearCounts:
    """Sum the counts of several sequences."""
    parts = list(parts)
    out = ClearCounts(iou_distances=parts[0].iou_distances if parts else True)
    for p in parts:
        out = out + p
    return out
