"""Parity of HOTA, MOTA, IDF1 with TrackEval 1.3.0 and of CLEAR with motmetrics (``docs/internals.md``).

Three seeded synthetic sequences (noisy boxes, misses, false positives, identity
switches, re-born tracks) are written in MOTChallenge layout and scored by TrackEval
(``DO_PREPROC=False``, ``docs/metrics.md``) and by :func:`omnibench.evaluation.api.evaluate_job`
with IoU matching; values must agree to 1e-6.
"""

from __future__ import annotations

import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.model import GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job

trackeval = pytest.importorskip("trackeval", reason="trackeval (installed --no-deps) is needed for the parity test")
mm = pytest.importorskip("motmetrics")

SIZE = (1920, 1080)
SETTINGS = EvaluationSettings(matching="iou", warmup_frames=0, timing_warmup_frames=0, bootstrap=0)


def synthetic_sequence(seed: int, frames: int = 60, objects: int = 6):
    """GT boxes per frame and tracker boxes per frame as lists of (id, x, y, w, h)."""
    rng = np.random.default_rng(seed)
    start = rng.uniform([100, 100], [1600, 800], size=(objects, 2))
    vel = rng.uniform(-6, 6, size=(objects, 2))
    wh = rng.uniform([30, 60], [80, 160], size=(objects, 2))
    life = [(int(rng.integers(0, frames // 3)), int(rng.integers(2 * frames // 3, frames + 1))) for _ in range(objects)]
    gt, tr = {}, {}
    track_of = {k: k + 1 for k in range(objects)}
    next_id = objects + 1
    for f in range(frames):
        gt[f], tr[f] = [], []
        for k in range(objects):
            if not life[k][0] <= f < life[k][1]:
                continue
            x, y = start[k] + vel[k] * f
            gt[f].append((k + 1, x, y, wh[k, 0], wh[k, 1]))
            if rng.random() < 0.1:
                continue  # missed
            if rng.random() < 0.03:
                track_of[k] = next_id  # identity switch / re-birth
                next_id += 1
            noise = rng.normal(0, 4, size=4)
            tr[f].append((track_of[k], x + noise[0], y + noise[1], wh[k, 0] + noise[2], wh[k, 1] + noise[3]))
        if rng.random() < 0.3:
            tr[f].append((1000 + f, *rng.uniform([0, 0], [1800, 900]), 50.0, 90.0))
    return gt, tr


def write_mot(tmp_path, name, gt, tr):
    seq_dir = tmp_path / "gt" / name / "gt"
    seq_dir.mkdir(parents=True)
    with open(seq_dir / "gt.txt", "w") as fh:
        for f, rows in gt.items():
            for i, x, y, w, h in rows:
                fh.write(f"{f + 1},{i},{x:.6f},{y:.6f},{w:.6f},{h:.6f},1,1,1\n")
    tdir = tmp_path / "trackers" / "ours" / "data"
    tdir.mkdir(parents=True, exist_ok=True)
    with open(tdir / f"{name}.txt", "w") as fh:
        for f, rows in tr.items():
            for i, x, y, w, h in rows:
                fh.write(f"{f + 1},{i},{x:.6f},{y:.6f},{w:.6f},{h:.6f},1,-1,-1,-1\n")


def read_back(rows):
    """Round boxes like the text files do, so both sides see the same numbers."""
    return [(i, float(f"{x:.6f}"), float(f"{y:.6f}"), float(f"{w:.6f}"), float(f"{h:.6f}")) for i, x, y, w, h in rows]


def ours(build, name, gt, tr, frames, settings=SETTINGS):
    objects = {f: [GroundTruthObject(i, "pedestrian", Box(x, y, w, h)) for i, x, y, w, h in read_back(rows)]
               for f, rows in gt.items()}
    clip = build.make_clip(objects, num_frames=frames, size=SIZE, clip_id=name)
    dets = {f: [Box(x, y, w, h) for _, x, y, w, h in read_back(rows)] for f, rows in tr.items()}
    tracks = {f: [(i, j, Box(x, y, w, h), None) for j, (i, x, y, w, h) in enumerate(read_back(rows))]
              for f, rows in tr.items()}
    rec = build.record(dets, SIZE, per_frame_tracks=tracks)
    return evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(), image_size=SIZE,
                        periodic=False, settings=settings, pixel=None, detector_label="d", tracker_label="t")


def run_trackeval(tmp_path, seqs):
    eval_cfg = {"USE_PARALLEL": False, "PRINT_RESULTS": False, "PRINT_CONFIG": False, "TIME_PROGRESS": False,
                "OUTPUT_SUMMARY": False, "OUTPUT_DETAILED": False, "PLOT_CURVES": False, "LOG_ON_ERROR": None}
    ds_cfg = {"GT_FOLDER": str(tmp_path / "gt"), "TRACKERS_FOLDER": str(tmp_path / "trackers"),
              "OUTPUT_FOLDER": str(tmp_path / "out"), "TRACKERS_TO_EVAL": ["ours"], "SKIP_SPLIT_FOL": True,
              "SEQ_INFO": seqs, "DO_PREPROC": False, "PRINT_CONFIG": False}
    metrics = [trackeval.metrics.HOTA(), trackeval.metrics.CLEAR({"THRESHOLD": 0.5, "PRINT_CONFIG": False}),
               trackeval.metrics.Identity({"THRESHOLD": 0.5, "PRINT_CONFIG": False})]
    res, _ = trackeval.Evaluator(eval_cfg).evaluate([trackeval.datasets.MotChallenge2DBox(ds_cfg)], metrics)
    return res["MotChallenge2DBox"]["ours"]


@pytest.fixture(scope="module")
def sequences():
    return {f"seq{s}": (60 + 10 * s, *synthetic_sequence(s, frames=60 + 10 * s)) for s in range(3)}


def test_hota_mota_idf1_equal_trackeval_on_three_sequences(tmp_path, build, sequences):
    for name, (_frames, gt, tr) in sequences.items():
        write_mot(tmp_path, name, gt, tr)
    te = run_trackeval(tmp_path, {name: v[0] for name, v in sequences.items()})
    jobs = []
    for name, (frames, gt, tr) in sequences.items():
        job = ours(build, name, gt, tr, frames)
        jobs.append(job)
        ref = te[name]["pedestrian"]
        one = combine([job], SETTINGS).methods["d+t"].tracking
        assert ref["CLEAR"]["IDSW"] > 0 and ref["CLEAR"]["CLR_FP"] > 0  # the sequences exercise switches and FPs
        assert one.hota["hota"] == pytest.approx(float(np.mean(ref["HOTA"]["HOTA"])), abs=1e-6)
        assert one.hota["deta"] == pytest.approx(float(np.mean(ref["HOTA"]["DetA"])), abs=1e-6)
        assert one.hota["assa"] == pytest.approx(float(np.mean(ref["HOTA"]["AssA"])), abs=1e-6)
        assert one.hota["loca"] == pytest.approx(float(np.mean(ref["HOTA"]["LocA"])), abs=1e-6)
        assert one.clear["mota"] == pytest.approx(ref["CLEAR"]["MOTA"], abs=1e-6)
        assert one.clear["motp"] == pytest.approx(ref["CLEAR"]["MOTP"], abs=1e-6)
        assert one.clear["idsw"] == ref["CLEAR"]["IDSW"]
        assert one.clear["idf1"] == pytest.approx(ref["Identity"]["IDF1"], abs=1e-6)
    combined = combine(jobs, SETTINGS).methods["d+t"].tracking
    ref = te["COMBINED_SEQ"]["pedestrian"]
    assert combined.hota["hota"] == pytest.approx(float(np.mean(ref["HOTA"]["HOTA"])), abs=1e-6)
    assert combined.clear["mota"] == pytest.approx(ref["CLEAR"]["MOTA"], abs=1e-6)
    assert combined.clear["idf1"] == pytest.approx(ref["Identity"]["IDF1"], abs=1e-6)


@pytest.mark.parametrize("name", ["seq0", "seq1", "seq2"])
@pytest.mark.parametrize("rule", ["iou", "centre_distance"])
def test_clear_equals_motmetrics_on_the_same_input(build, sequences, name, rule):
    frames, gt, tr = sequences[name]
    settings = SETTINGS.model_copy(update={"matching": rule, "distance_threshold_px": 12.0})
    job = ours(build, name, gt, tr, frames, settings)
    acc = mm.MOTAccumulator(auto_id=True)
    for f in range(frames):
        g, t = read_back(gt.get(f, [])), read_back(tr.get(f, []))
        a = np.array([r[1:] for r in g]).reshape(-1, 4)
        b = np.array([r[1:] for r in t], dtype=np.float32).reshape(-1, 4).astype(float)  # records are float32
        if rule == "iou":
            d = _iou_distance(a, b)
        else:
            b64 = np.array([r[1:] for r in t]).reshape(-1, 4)
            centre = (b64[:, :2] + b64[:, 2:] / 2).astype(np.float32).astype(float)  # p_det as recorded
            d = np.sqrt(mm.distances.norm2squared_matrix(a[:, :2] + a[:, 2:] / 2, centre, max_d2=12.0**2))
        acc.update([r[0] for r in g], [r[0] for r in t], d)
    ref = mm.metrics.create().compute(acc, metrics=["mota", "motp", "idf1", "idp", "idr", "num_switches",
                                                    "num_fragmentations", "mostly_tracked", "partially_tracked",
                                                    "mostly_lost", "num_false_positives", "num_misses",
                                                    "num_matches"],
                                      name="x").iloc[0]
    c = combine([job], settings).methods["d+t"].tracking.clear
    assert c["mota"] == pytest.approx(ref["mota"], abs=1e-9)
    assert c["motp"] == pytest.approx(1.0 - ref["motp"] if rule == "iou" else ref["motp"], abs=1e-6)
    for k in ("idf1", "idp", "idr"):
        assert c[k] == pytest.approx(ref[k], abs=1e-9)
    assert (c["idsw"], c["frag"], c["mt"], c["pt"], c["ml"], c["fp"], c["fn"]) == (
        ref["num_switches"], ref["num_fragmentations"], ref["mostly_tracked"], ref["partially_tracked"],
        ref["mostly_lost"], ref["num_false_positives"], ref["num_misses"])
    # omnibench's matches are every matched pair (TrackEval's CLR_TP); motmetrics' num_matches leaves switches out
    assert c["matches"] == ref["num_matches"] + ref["num_switches"] and c["idsw"] > 0


def test_hota_of_perfect_tracking_is_one(build, sequences):
    frames, gt, _ = sequences["seq0"]
    job = ours(build, "seq0", gt, gt, frames)
    h = combine([job], SETTINGS).methods["d+t"].tracking.hota
    assert h["hota"] == pytest.approx(1.0) and h["assa"] == pytest.approx(1.0)


def _iou_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Plain (non-periodic) ``1 - IoU`` with NaN below 0.5, computed independently of omnibench."""
    if len(a) == 0 or len(b) == 0:
        return np.empty((len(a), len(b)))
    x0 = np.maximum(a[:, None, 0], b[None, :, 0])
    y0 = np.maximum(a[:, None, 1], b[None, :, 1])
    x1 = np.minimum(a[:, None, 0] + a[:, None, 2], b[None, :, 0] + b[None, :, 2])
    y1 = np.minimum(a[:, None, 1] + a[:, None, 3], b[None, :, 1] + b[None, :, 3])
    inter = np.clip(x1 - x0, 0, None) * np.clip(y1 - y0, 0, None)
    union = (a[:, 2] * a[:, 3])[:, None] + (b[:, 2] * b[:, 3])[None, :] - inter
    d = 1.0 - inter / union
    d[d > 0.5] = np.nan
    return d
