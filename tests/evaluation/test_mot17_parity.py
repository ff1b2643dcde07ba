"""MOTChallenge ignore rules scored as TrackEval scores them (``docs/metrics.md``).

A seeded MOT17-style sequence holds scored pedestrians (class 1, flag 1) beside every kind of
row TrackEval's ``MotChallenge2DBox`` pre-processing treats specially: a pedestrian with flag 0,
a car and a bicycle (flag 0), an occluder (9), and the distractor classes person on vehicle (2,
overlapping the bicycle), static person (7), distractor (8) and reflection (12). The tracker
follows all of them, with misses, identity switches, boxes shifted off the distractors (IoU
below 0.5, centre inside) and clutter. The ground truth is read by omnibench's MOT reader and
scored by :func:`omnibench.evaluation.api.evaluate_job`; TrackEval 1.3.0 scores the same files
with its pre-processing on (``BENCHMARK=MOT17``, ``DO_PREPROC=True``). CLEAR, identity and HOTA
must agree.
"""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.formats.mot import read_mot
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job
from tests.evaluation.conftest import record

trackeval = pytest.importorskip("trackeval", reason="trackeval (installed --no-deps) is needed for the parity test")

SIZE = (640, 360)
FRAMES = 50
SETTINGS = EvaluationSettings(matching="iou", warmup_frames=0, timing_warmup_frames=0, bootstrap=0)
#: (MOT17 class, flag, tracked by the tracker) of the rows besides the scored pedestrians.
SPECIAL = ((1, 0, True), (3, 0, True), (9, 0, True), (7, 0, True), (8, 0, True), (12, 1, True), (7, 1, True))


def sequence(seed: int):
    """GT rows ``(frame, id, x, y, w, h, flag, class)`` and tracker rows ``(frame, id, x, y, w, h)``."""
    rng = np.random.default_rng(seed)
    gt, tr = [], []
    objects = [(k + 1, 1, 1) for k in range(6)] + [(7 + k, c, flag) for k, (c, flag, _) in enumerate(SPECIAL)]
    start = rng.uniform([120, 80], [460, 200], size=(len(objects), 2))
    vel = rng.uniform(-2.0, 2.0, size=(len(objects), 2))
    wh = rng.uniform([20, 50], [45, 90], size=(len(objects), 2))
    track_of = {oid: oid for oid, _, _ in objects}
    next_id = 100
    for f in range(FRAMES):
        boxes = {}
        for k, (oid, cls, flag) in enumerate(objects):
            x, y = start[k] + vel[k] * f
            boxes[oid] = (x, y, wh[k, 0], wh[k, 1])
            gt.append((f, oid, x, y, wh[k, 0], wh[k, 1], flag, cls))
        # a bicycle (4, flag 0) under a person on vehicle (2): the two overlap with IoU about 0.6
        bx, by = 300 + 1.5 * f, 200.0
        gt.append((f, 50, bx, by, 40.0, 60.0, 0, 4))
        gt.append((f, 51, bx + 4, by - 6, 40.0, 62.0, 0, 2))
        boxes[50] = (bx + 2, by - 3, 40.0, 61.0)
        for oid, (x, y, w, h) in boxes.items():
            if rng.random() < 0.12:
                continue  # missed
            if rng.random() < 0.04:
                track_of[oid] = next_id  # identity switch
                next_id += 1
            if oid in (10, 11, 12, 13) and rng.random() < 0.3:
                dx = 0.45 * w  # shifted off a distractor: IoU < 0.5, centre still inside
            else:
                dx = rng.normal(0, 2)
            noise = rng.normal(0, 2, size=3)
            tr.append((f, track_of.get(oid, 60), x + dx, y + noise[0], w + noise[1], h + noise[2]))
        if rng.random() < 0.3:
            tr.append((f, 1000 + f, *rng.uniform([0, 0], [580, 280]), 30.0, 60.0))
    return gt, tr


def write_sequence(root, name, gt, tr):
    """MOTChallenge layout for TrackEval (``gt/<name>/gt/gt.txt``) and omnibench (same folder, ``img1/``)."""
    seq = root / "gt" / name
    (seq / "gt").mkdir(parents=True)
    (seq / "img1").mkdir()
    for f in range(FRAMES):
        cv2.imwrite(str(seq / "img1" / f"{f + 1:06d}.jpg"), np.zeros((SIZE[1], SIZE[0], 3), np.uint8))
    (seq / "seqinfo.ini").write_text(f"[Sequence]\nname={name}\nimDir=img1\nframeRate=30\nseqLength={FRAMES}\n"
                                     f"imWidth={SIZE[0]}\nimHeight={SIZE[1]}\nimExt=.jpg\n")
    (seq / "gt" / "gt.txt").write_text("".join(f"{f + 1},{i},{x:.3f},{y:.3f},{w:.3f},{h:.3f},{flag},{c},1\n"
                                               for f, i, x, y, w, h, flag, c in gt))
    data = root / "trackers" / "ours" / "data"
    data.mkdir(parents=True, exist_ok=True)
    (data / f"{name}.txt").write_text("".join(f"{f + 1},{i},{x:.3f},{y:.3f},{w:.3f},{h:.3f},1,-1,-1,-1\n"
                                              for f, i, x, y, w, h in tr))
    return seq


def ours(clip, tr):
    rows = [(f, i, *(float(f"{v:.3f}") for v in (x, y, w, h))) for f, i, x, y, w, h in tr]
    dets = {f: [] for f in range(FRAMES)}
    tracks = {f: [] for f in range(FRAMES)}
    for f, i, x, y, w, h in rows:
        tracks[f].append((i, len(dets[f]), Box(x, y, w, h), None))
        dets[f].append(Box(x, y, w, h))
    rec = record(dets, SIZE, per_frame_tracks=tracks)
    job = evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(), image_size=SIZE,
                       periodic=False, settings=SETTINGS, pixel=None, detector_label="d", tracker_label="t")
    return combine([job], SETTINGS).methods["d+t"].tracking


def run_trackeval(root, seqs):
    eval_cfg = {"USE_PARALLEL": False, "PRINT_RESULTS": False, "PRINT_CONFIG": False, "TIME_PROGRESS": False,
                "OUTPUT_SUMMARY": False, "OUTPUT_DETAILED": False, "PLOT_CURVES": False, "LOG_ON_ERROR": None}
    ds_cfg = {"GT_FOLDER": str(root / "gt"), "TRACKERS_FOLDER": str(root / "trackers"),
              "OUTPUT_FOLDER": str(root / "out"), "TRACKERS_TO_EVAL": ["ours"], "SKIP_SPLIT_FOL": True,
              "SEQ_INFO": seqs, "BENCHMARK": "MOT17", "DO_PREPROC": True, "PRINT_CONFIG": False}
    metrics = [trackeval.metrics.HOTA(), trackeval.metrics.CLEAR({"THRESHOLD": 0.5, "PRINT_CONFIG": False}),
               trackeval.metrics.Identity({"THRESHOLD": 0.5, "PRINT_CONFIG": False})]
    res, _ = trackeval.Evaluator(eval_cfg).evaluate([trackeval.datasets.MotChallenge2DBox(ds_cfg)], metrics)
    return res["MotChallenge2DBox"]["ours"]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_clear_with_distractors_and_flag0_rows_equals_trackeval(tmp_path, seed):
    name = f"MOT17-{seed:02d}"
    gt, tr = sequence(seed)
    seq = write_sequence(tmp_path, name, gt, tr)
    clip = read_mot(seq)
    rules = {o.ignore_rule for objs in clip.ground_truth.values() for o in objs if o.ignore}
    assert rules == {"match", "none"} and clip.info.has_track_ids
    ref = run_trackeval(tmp_path, {name: FRAMES})[name]["pedestrian"]
    t = ours(clip, tr)
    c = t.clear
    assert ref["CLEAR"]["IDSW"] > 0 and ref["CLEAR"]["CLR_FP"] > 0
    assert (c["gt"], c["matches"], c["fp"], c["fn"], c["idsw"]) == (
        ref["CLEAR"]["CLR_TP"] + ref["CLEAR"]["CLR_FN"], ref["CLEAR"]["CLR_TP"], ref["CLEAR"]["CLR_FP"],
        ref["CLEAR"]["CLR_FN"], ref["CLEAR"]["IDSW"])
    assert c["mota"] == pytest.approx(ref["CLEAR"]["MOTA"], abs=1e-9)
    assert c["motp"] == pytest.approx(ref["CLEAR"]["MOTP"], abs=1e-6)
    assert (c["mt"], c["pt"], c["ml"]) == (ref["CLEAR"]["MT"], ref["CLEAR"]["PT"], ref["CLEAR"]["ML"])
    assert c["idf1"] == pytest.approx(ref["Identity"]["IDF1"], abs=1e-9)
    assert t.hota["hota"] == pytest.approx(float(np.mean(ref["HOTA"]["HOTA"])), abs=1e-6)

    # the rules matter here: treating every ignored row as an ignore region scores differently
    regions = {f: tuple(replace(o, ignore_rule="region") for o in objs) for f, objs in clip.ground_truth.items()}
    assert ours(replace(clip, ground_truth=regions), tr).clear["fp"] < c["fp"]
