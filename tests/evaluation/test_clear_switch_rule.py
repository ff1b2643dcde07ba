"""CLEAR-MOT's correspondence rule: omnibench follows py-motmetrics, where TrackEval differs (``docs/metrics.md``).

Two crafted sequences, each scored by :class:`omnibench.evaluation.clear.ClearAccumulator`, motmetrics 1.4.0's
``MOTAccumulator`` and TrackEval 1.3.0's ``CLEAR`` on the same IoUs (threshold 0.5):

* **An object missed for a frame, then found by its old track and a better one.** The CLEAR-MOT mapping keeps an
  object's last correspondence while it is missed, and step 1 of the published procedure re-establishes it when the
  pair still matches: no identity switch (omnibench, motmetrics). TrackEval favours only the matches of the
  previous frame, so after the gap its assignment takes the track of the higher IoU and counts a switch.
* **Two matches of high IoU against three of low IoU.** CLEAR-MOT's assignment makes as many matches as it can,
  then minimises the total distance (omnibench, motmetrics: 3 matches); TrackEval maximises the summed IoU
  (2 matches, one more miss and one more false positive).
"""

from __future__ import annotations

import numpy as np
import pytest

from omnibench.evaluation.clear import ClearAccumulator

trackeval = pytest.importorskip("trackeval", reason="trackeval (installed --no-deps) is needed for this comparison")
mm = pytest.importorskip("motmetrics")

THRESHOLD = 0.5

# frames of (gt ids, track ids, IoU matrix gt x track); IoU 0 = no overlap
GAP = [
    ([1], [1], [[0.95]]),
    ([1], [3], [[0.0]]),  # the object is missed (track 3 is elsewhere)
    ([1], [1, 2], [[0.60, 0.90]]),  # its old track still matches, a new one matches better
    ([1], [1, 2], [[0.60, 0.90]]),
]
# a chain gt 1 - track 1 - gt 2 - track 2 - gt 3 - track 3: three matches of IoU 0.51, or two of 0.99 (1.98 > 1.53)
CHAIN = [([1, 2, 3], [1, 2, 3], [[0.51, 0.00, 0.00], [0.99, 0.51, 0.00], [0.00, 0.99, 0.51]])]


def omnibench_counts(frames):
    acc = ClearAccumulator(iou_distances=True)
    for f, (g, t, iou) in enumerate(frames):
        iou = np.asarray(iou, float).reshape(len(g), len(t))
        acc.update(f, np.array(g), np.array(t), np.where(iou >= THRESHOLD, 1.0 - iou, np.nan))
    c = acc.counts()
    return {"idsw": c.idsw, "matches": c.matches, "fp": c.fp, "fn": c.fn}


def motmetrics_counts(frames):
    acc = mm.MOTAccumulator(auto_id=False)
    for f, (g, t, iou) in enumerate(frames):
        iou = np.asarray(iou, float).reshape(len(g), len(t))
        acc.update(g, t, np.where(iou >= THRESHOLD, 1.0 - iou, np.nan), frameid=f)
    s = mm.metrics.create().compute(acc, metrics=["num_switches", "num_matches", "num_false_positives",
                                                  "num_misses"], name="s").loc["s"]
    return {"idsw": int(s["num_switches"]), "matches": int(s["num_matches"]) + int(s["num_switches"]),
            "fp": int(s["num_false_positives"]), "fn": int(s["num_misses"])}


def trackeval_counts(frames):
    gt_ids = sorted({i for g, _, _ in frames for i in g})
    tr_ids = sorted({i for _, t, _ in frames for i in t})
    data = {"num_timesteps": len(frames), "num_gt_ids": len(gt_ids), "num_tracker_ids": len(tr_ids),
            "num_gt_dets": sum(len(g) for g, _, _ in frames), "num_tracker_dets": sum(len(t) for _, t, _ in frames),
            "gt_ids": [np.array([gt_ids.index(i) for i in g], int) for g, _, _ in frames],
            "tracker_ids": [np.array([tr_ids.index(i) for i in t], int) for _, t, _ in frames],
            "similarity_scores": [np.asarray(iou, float).reshape(len(g), len(t)) for g, t, iou in frames]}
    r = trackeval.metrics.CLEAR({"THRESHOLD": THRESHOLD, "PRINT_CONFIG": False}).eval_sequence(data)
    return {"idsw": int(r["IDSW"]), "matches": int(r["CLR_TP"]), "fp": int(r["CLR_FP"]), "fn": int(r["CLR_FN"])}


def test_a_correspondence_kept_through_a_miss_is_no_switch():
    ours = omnibench_counts(GAP)
    assert ours == motmetrics_counts(GAP) == {"idsw": 0, "matches": 3, "fp": 3, "fn": 1}
    assert trackeval_counts(GAP) == {"idsw": 1, "matches": 3, "fp": 3, "fn": 1}  # it switches to track 2 after the gap


def test_the_assignment_makes_the_most_matches_first():
    ours = omnibench_counts(CHAIN)
    assert ours == motmetrics_counts(CHAIN) == {"idsw": 0, "matches": 3, "fp": 0, "fn": 0}
    assert trackeval_counts(CHAIN) == {"idsw": 0, "matches": 2, "fp": 1, "fn": 1}
