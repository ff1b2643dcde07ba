"""TrackEval and py-motmetrics on a synthetic MOTChallenge sequence, one tool per process (the benchmark's children).

``python -m benchmarks.reference_tools trackeval|motmetrics ROOT NAME OUT`` scores the sequence ``NAME`` written by
:func:`benchmarks.mot_sequences.write_sequence` under ``ROOT`` (IoU 0.5) and writes the numbers as JSON to ``OUT``.
Both tools are dev dependencies only: omnibench never imports them.

py-motmetrics' own IoU helper (``motmetrics.distances.iou_matrix``) calls ``np.asfarray``, which numpy 2 removed;
the distance matrices are computed here instead, with its documented convention: distance ``1 - IoU``, NaN (no
pair) where ``1 - IoU > 0.5``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from benchmarks.mot_sequences import TRACKER

THRESHOLD = 0.5


def trackeval_numbers(root: Path, name: str) -> dict[str, float]:
    """CLEAR, Identity and HOTA of TrackEval's ``MotChallenge2DBox`` (MOT17 pre-processing)."""
    import trackeval

    frames = int(next(line.split("=")[1] for line in (root / "gt" / name / "seqinfo.ini").read_text().splitlines()
                      if line.startswith("seqLength")))
    eval_cfg = {"USE_PARALLEL": False, "PRINT_RESULTS": False, "PRINT_CONFIG": False, "TIME_PROGRESS": False,
                "OUTPUT_SUMMARY": False, "OUTPUT_DETAILED": False, "PLOT_CURVES": False, "LOG_ON_ERROR": None,
                "DISPLAY_LESS_PROGRESS": True}
    ds_cfg = {"GT_FOLDER": str(root / "gt"), "TRACKERS_FOLDER": str(root / "trackers"),
              "OUTPUT_FOLDER": str(root / "trackeval-out"), "TRACKERS_TO_EVAL": [TRACKER], "SKIP_SPLIT_FOL": True,
              "SEQ_INFO": {name: frames}, "BENCHMARK": "MOT17", "DO_PREPROC": True, "PRINT_CONFIG": False}
    metrics = [trackeval.metrics.HOTA(), trackeval.metrics.CLEAR({"THRESHOLD": THRESHOLD, "PRINT_CONFIG": False}),
               trackeval.metrics.Identity({"THRESHOLD": THRESHOLD, "PRINT_CONFIG": False})]
    res, _ = trackeval.Evaluator(eval_cfg).evaluate([trackeval.datasets.MotChallenge2DBox(ds_cfg)], metrics)
    r = res["MotChallenge2DBox"][TRACKER][name]["pedestrian"]
    c, i = r["CLEAR"], r["Identity"]
    return {"mota": float(c["MOTA"]), "motp": float(c["MOTP"]), "idf1": float(i["IDF1"]),
            "hota": float(np.mean(r["HOTA"]["HOTA"])), "deta": float(np.mean(r["HOTA"]["DetA"])),
            "assa": float(np.mean(r["HOTA"]["AssA"])), "idsw": int(c["IDSW"]), "fp": int(c["CLR_FP"]),
            "fn": int(c["CLR_FN"]), "matches": int(c["CLR_TP"])}


def _iou_distances(gt: np.ndarray, hyp: np.ndarray) -> np.ndarray:
    """motmetrics' ``iou_matrix(gt, hyp, max_iou=0.5)`` on ``(x, y, w, h)`` rows, computed with numpy."""
    g, h = gt[:, None, :], hyp[None, :, :]
    ix = np.maximum(0.0, np.minimum(g[..., 0] + g[..., 2], h[..., 0] + h[..., 2]) - np.maximum(g[..., 0], h[..., 0]))
    iy = np.maximum(0.0, np.minimum(g[..., 1] + g[..., 3], h[..., 1] + h[..., 3]) - np.maximum(g[..., 1], h[..., 1]))
    inter = ix * iy
    union = g[..., 2] * g[..., 3] + h[..., 2] * h[..., 3] - inter
    dist = 1.0 - inter / union
    dist[dist > THRESHOLD] = np.nan
    return dist


def motmetrics_numbers(root: Path, name: str) -> dict[str, float]:
    """CLEAR and identity metrics of py-motmetrics (frames read with its own MOT reader)."""
    import motmetrics as mm

    gt = mm.io.loadtxt(str(root / "gt" / name / "gt" / "gt.txt"), fmt="mot15-2D", min_confidence=1)
    res = mm.io.loadtxt(str(root / "trackers" / TRACKER / "data" / f"{name}.txt"), fmt="mot15-2D")
    acc = mm.MOTAccumulator(auto_id=False)
    cols = ["X", "Y", "Width", "Height"]
    g_frames = gt.index.get_level_values(0).to_numpy()
    r_frames = res.index.get_level_values(0).to_numpy()
    g_ids, r_ids = gt.index.get_level_values(1).to_numpy(), res.index.get_level_values(1).to_numpy()
    g_box, r_box = gt[cols].to_numpy(float), res[cols].to_numpy(float)
    for f in np.union1d(g_frames, r_frames):
        gs = slice(*np.searchsorted(g_frames, [f, f + 1]))
        rs = slice(*np.searchsorted(r_frames, [f, f + 1]))
        acc.update(g_ids[gs], r_ids[rs], _iou_distances(g_box[gs], r_box[rs]), frameid=int(f))
    summary = mm.metrics.create().compute(acc, metrics=["mota", "motp", "idf1", "num_switches", "num_false_positives",
                                                        "num_misses", "num_matches"], name="seq")
    row = summary.loc["seq"]
    return {"mota": float(row["mota"]), "motp": float(row["motp"]), "idf1": float(row["idf1"]),
            "idsw": int(row["num_switches"]), "fp": int(row["num_false_positives"]), "fn": int(row["num_misses"]),
            "matches": int(row["num_matches"]) + int(row["num_switches"])}  # its matches leave the switches out


def main(argv: list[str]) -> None:
    tool, root, name, out = argv
    numbers = (trackeval_numbers if tool == "trackeval" else motmetrics_numbers)(Path(root), name)
    Path(out).write_text(json.dumps(numbers))


if __name__ == "__main__":
    main(sys.argv[1:])
