"""The work a job does, as plain functions that run in any process (local pool or dask worker).

Each function takes a picklable job description, opens the clip itself, streams its
frames one at a time (decoder -> detector -> trackers -> records: nothing holds a
whole clip), and writes its outputs atomically: the files go into a temporary folder
that is renamed into place only when complete, so a killed job leaves nothing that
looks finished.
"""

from __future__ import annotations

import os
import pickle
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from omnibench import storage
from omnibench.clips.model import Clip
from omnibench.runner.plan import ClipRef, DetectJob, EvalJob

DETECT_FILES = ("detections.parquet", "timings.parquet", "pixels.parquet", "job.json")
PIXEL_COLUMNS = ("frame", "tp", "fp", "fn", "tn", "shadow_errors", "shadow_pixels")


@dataclass(frozen=True)
class JobDone:
    """What a finished job reports back to the runner."""

    job_id: str
    kind: str
    frames: int
    seconds: float


def open_ref(ref: ClipRef) -> Clip:
    """Open the clip a :class:`ClipRef` points to, with its configured id."""
    from omnibench.clips.loader import open_clip, open_manifest

    if ref.kind == "manifest":
        clip = open_manifest(ref.path)
    else:
        clip = open_clip(ref.path, format=ref.format)
    if clip.info.clip_id != ref.clip_id:
        from dataclasses import replace

        clip = replace(clip, info=replace(clip.info, clip_id=ref.clip_id))
    return clip


def frame_count(ref: ClipRef) -> int:
    """Frames the run uses from a clip (the clip's length, capped by the config's ``frames``)."""
    n = open_ref(ref).info.num_frames
    return min(n, ref.frames) if ref.frames else n


def generate(ref: ClipRef, clips_cache: str, progress: Any = None) -> JobDone:
    """Generate a synthetic clip into the cache (once; content-addressed by ``ref.key``)."""
    from omnibench.clips.synth.generate import generate_clip
    from omnibench.clips.synth.presets import scene_for

    t0 = time.perf_counter()
    final = Path(clips_cache) / ref.key
    if (final / "clip.omnibench.json").is_file():
        return JobDone(ref.clip_id, "generate", 0, 0.0)
    req = ref.synthetic or {}
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{ref.key[:12]}.", dir=final.parent))
    try:
        size = tuple(int(v) for v in req["size"].split("x")) if req.get("size") else None
        callback = _progress_callback(progress, ref.clip_id)
        generate_clip(scene_for(req["scene"]), tmp, seed=req["seed"], seconds=req.get("seconds"), fps=req.get("fps"),
                      size=size, progress=callback)
        _commit_dir(tmp, final)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return JobDone(ref.clip_id, "generate", 0, time.perf_counter() - t0)


def detect(job: DetectJob, out_dir: str, progress: Any = None) -> JobDone:
    """Run one detector (and its trackers) over one clip or chunk; write the record tables."""
    import cv2

    from omnibench import registry
    from omnibench.evaluation.pixel import PixelConfusion
    from omnibench.records import JobRecorder

    cv2.setNumThreads(1)
    t_start = time.perf_counter()
    clip = open_ref(job.clip)
    n = min(clip.info.num_frames, job.clip.frames or clip.info.num_frames)
    stop = min(job.stop, n)
    detector = registry.detectors.create(job.detector.name, job.detector.params)
    trackers = [registry.trackers.create(t.name, t.params) for t in job.trackers]
    detector.reset(clip.info)
    for tr in trackers:
        tr.reset(clip.info)
    rec = JobRecorder()
    track_recs = [JobRecorder() for _ in trackers]
    pixel_rows: list[tuple] = []
    meta: dict[str, Any] = {}
    label_mask = clip.label_mask

    def handle(out) -> None:
        f = out.frame_index
        record = job.start <= f < stop
        if not meta:
            meta.update(image_size=list(out.image_size), periodic=bool(out.periodic))
        if record:
            rec.add_detections(out)
            labels = label_mask(f) if label_mask is not None else None
            if labels is not None:
                pc = PixelConfusion()
                pc.add(out.mask, labels, clip.roi, where=f"{clip.info.source} frame {f}")
                pixel_rows.append((f, pc.tp, pc.fp, pc.fn, pc.tn, pc.shadow_errors, pc.shadow_pixels))
        for tr, trec in zip(trackers, track_recs, strict=True):
            t0 = time.perf_counter()
            states = tr.update(out)
            ms = (time.perf_counter() - t0) * 1000.0
            if record:
                trec.add_tracks(f, states, ms)

    callback = _progress_callback(progress, job.job_id)
    fed = 0
    feed_stop = min(n, stop + detector.latency)  # a look-ahead detector reports frame stop-1 one frame later
    for i, frame in enumerate(clip.frames()):
        if i >= feed_stop:
            break
        if i < job.warmup_start:
            continue
        out = detector.process(frame, i)
        if out is not None:
            handle(out)
        fed += 1
        if callback is not None and fed % 25 == 0:
            callback(fed)
    if feed_stop >= n:
        for out in detector.flush():
            handle(out)
    if callback is not None:
        callback(fed)

    final = Path(out_dir)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{final.name}.", dir=final.parent))
    try:
        storage.write_parquet(tmp / "detections.parquet", rec.detection_table())
        storage.write_parquet(tmp / "timings.parquet", rec.timing_table())
        storage.write_parquet(tmp / "pixels.parquet", pd.DataFrame(pixel_rows, columns=list(PIXEL_COLUMNS), dtype="int64"))
        for tr_ref, trec in zip(job.trackers, track_recs, strict=True):
            storage.write_parquet(tmp / f"tracks-{_safe(tr_ref.label)}.parquet", trec.track_table())
            storage.write_parquet(tmp / f"timings-{_safe(tr_ref.label)}.parquet", trec.timing_table())
        seconds = time.perf_counter() - t_start
        storage.write_json(tmp / "job.json", {
            "kind": "detect", "job_id": job.job_id, "clip_id": job.clip.clip_id, "detector": job.detector.label,
            "detector_name": job.detector.name, "detector_params": job.detector.params,
            "trackers": [t.label for t in job.trackers], "frames": [job.start, stop], "warmup_start": job.warmup_start,
            "chunk": job.chunk_index, "has_pixel_labels": label_mask is not None, "seconds": seconds,
            "image_size": meta.get("image_size"), "periodic": meta.get("periodic"), "status": "finished",
        })
        _commit_dir(tmp, final)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return JobDone(job.job_id, "detect", stop - job.start, seconds)


def load_detect_tables(job_dirs: list[Path], tracker_labels: list[str]) -> dict[str, Any]:
    """Concatenate the tables of a clip's detect chunks (in chunk order)."""
    metas = [storage_json(d / "job.json") for d in job_dirs]
    tables: dict[str, Any] = {
        "detections": pd.concat([pd.read_parquet(d / "detections.parquet") for d in job_dirs], ignore_index=True),
        "timings": pd.concat([pd.read_parquet(d / "timings.parquet") for d in job_dirs], ignore_index=True),
        "pixels": pd.concat([pd.read_parquet(d / "pixels.parquet") for d in job_dirs], ignore_index=True),
        "tracks": {},
        "tracker_timings": {},
        "meta": metas[0],
        "detect_seconds": sum(m["seconds"] for m in metas),
    }
    for label in tracker_labels:
        parts = []
        for m, d in zip(metas, job_dirs, strict=True):
            t = pd.read_parquet(d / f"tracks-{_safe(label)}.parquet")
            t["track_id"] = t["track_id"] + m["chunk"] * 1_000_000  # chunks restart ids; keep them distinct
            parts.append(t)
        tables["tracks"][label] = pd.concat(parts, ignore_index=True)
        tables["tracker_timings"][label] = pd.concat(
            [pd.read_parquet(d / f"timings-{_safe(label)}.parquet") for d in job_dirs], ignore_index=True)
    return tables


def evaluate(job: EvalJob, detect_dirs: list[str], out_dir: str, settings: dict[str, Any]) -> JobDone:
    """Evaluate one clip x detector (and each of its trackers); write the evaluations and match tables."""
    from omnibench.config import EvaluationSettings
    from omnibench.evaluation.api import evaluate_job

    t0 = time.perf_counter()
    cfg = EvaluationSettings.model_validate(settings)
    clip = open_ref(job.clip)
    tables = load_detect_tables([Path(d) for d in detect_dirs], [t.label for t in job.trackers])
    meta = tables["meta"]
    image_size = tuple(meta["image_size"]) if meta.get("image_size") else clip.info.ref_size
    periodic = bool(meta["periodic"]) if meta.get("periodic") is not None else clip.info.periodic
    pixel = _pixel_confusion(tables["pixels"], clip, cfg.warmup_frames) if meta.get("has_pixel_labels") else None
    results = []
    for tracker_label in [None] + [t.label for t in job.trackers]:
        tracks = tables["tracks"][tracker_label] if tracker_label else None
        timings = tables["timings"]
        if tracker_label:  # a detector + tracker method is timed by both
            timings = pd.concat([timings, tables["tracker_timings"][tracker_label]], ignore_index=True)
        results.append(evaluate_job(clip, tables["detections"], tracks, timings, image_size=image_size,
                                    periodic=periodic, settings=cfg, pixel=pixel if tracker_label is None else None,
                                    detector_label=job.detector.label, tracker_label=tracker_label))
    final = Path(out_dir)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{final.name}.", dir=final.parent))
    try:
        for k, res in enumerate(results):
            storage.write_parquet(tmp / f"matches-{k}.parquet", res.match_table())
        storage.write_bytes(tmp / "evaluation.pkl", pickle.dumps(results))
        storage.write_json(tmp / "job.json", {
            "kind": "evaluate", "job_id": job.job_id, "clip_id": job.clip.clip_id, "detector": job.detector.label,
            "trackers": [t.label for t in job.trackers], "detect_jobs": list(job.detect_jobs),
            "detect_seconds": tables["detect_seconds"], "seconds": time.perf_counter() - t0, "status": "finished",
            "image_size": list(image_size), "periodic": periodic,
        })
        _commit_dir(tmp, final)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return JobDone(job.job_id, "evaluate", 0, time.perf_counter() - t0)


def _pixel_confusion(pixels: pd.DataFrame, clip: Clip, warmup: int) -> Any:
    from omnibench.evaluation.pixel import PixelConfusion

    start, stop = clip.info.scored_range
    rows = pixels[(pixels["frame"] >= max(start, warmup)) & (pixels["frame"] < stop)]
    sums = {c: int(rows[c].sum()) for c in PIXEL_COLUMNS[1:]}
    return PixelConfusion(frames=len(rows), **sums)


def storage_json(path: Path) -> dict[str, Any]:
    """Read a JSON file written by :mod:`omnibench.storage`."""
    import json

    return json.loads(Path(path).read_text(encoding="utf-8"))


def _safe(label: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in label)


def _commit_dir(tmp: Path, final: Path) -> None:
    """Move a completed temporary folder into place (atomic rename; an existing result wins)."""
    try:
        os.rename(tmp, final)
    except OSError:
        if not final.is_dir():
            raise


def _progress_callback(progress: Any, key: str):
    if progress is None:
        return None

    def cb(done: int) -> None:
        try:
            progress.put((key, done))
        except Exception:  # progress is best effort; a closed queue must not fail the job
            pass

    return cb
