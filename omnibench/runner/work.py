"""The work a job does, as plain functions that run in any process (local pool or dask worker).

Each function takes a picklable job description, opens the clip itself, streams its
frames one at a time (decoder -> detectors -> trackers -> records: nothing holds a
whole clip; a detect pass hands each frame to every detect job of its clip,
:mod:`omnibench.runner.clip_pass`), and writes its outputs atomically: the files go into
a temporary folder that is renamed into place only when complete, so a killed job leaves
nothing that looks finished.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from omnibench import rundir, storage
from omnibench.clips.model import Clip, ClipInput
from omnibench.errors import OmnibenchError, StorageError, os_error
from omnibench.evaluation.pixel import PIXEL_COLUMNS
from omnibench.evaluation.stored import write_evaluations
from omnibench.rundir.records import DetectJobRecord, EvalJobRecord
from omnibench.runner.clip_pass import Member, run_pass
from omnibench.runner.plan import ClipPass, ClipRef, DetectJob, EvalJob, SharedPass


@dataclass(frozen=True)
class JobDone:
    """What a finished job reports back to the runner."""

    job_id: str
    kind: str
    frames: int
    seconds: float


def open_ref(ref: ClipRef) -> Clip:
    """Open the clip a :class:`ClipRef` points to, with its configured id."""
    from omnibench.clips.loader import open_source

    return open_source(ref.kind, ref.path, ref.format, ref.clip_id)


@dataclass(frozen=True)
class ClipSurvey:
    """What the runner learns from opening a clip before planning its jobs.

    Parameters
    ----------
    frames : int
        Frames the run uses (the clip's length, capped by the config's ``frames``).
    warnings : tuple of str
        The reader's warnings.
    inputs : tuple of ClipInput
        The files the clip is read from (fingerprinted into its jobs' identities, :mod:`omnibench.runner.inputs`).
    """

    frames: int
    warnings: tuple[str, ...]
    inputs: tuple[ClipInput, ...]


def survey(ref: ClipRef) -> ClipSurvey:
    """Open a clip for its frame count, reader warnings and input files."""
    clip = open_ref(ref)
    n = clip.info.num_frames
    return ClipSurvey(min(n, ref.frames) if ref.frames else n, clip.warnings, clip.inputs)


def generated_frames(ref: ClipRef) -> int:
    """The number of frames :func:`generate` renders for ``ref`` (its progress total); 0 when unknown."""
    from omnibench.clips.synth.generate import frame_count, resolve_scene
    from omnibench.clips.synth.presets import scene_for

    req = ref.synthetic or {}
    try:
        size = tuple(int(v) for v in req["size"].split("x")) if req.get("size") else None
        return frame_count(resolve_scene(scene_for(req["scene"]), req.get("seconds"), req.get("fps"), size))
    except (KeyError, ValueError, OmnibenchError):
        return 0


def generate(ref: ClipRef, clips_cache: str, progress: Any = None) -> JobDone:
    """Generate a synthetic clip into the cache (once; content-addressed by ``ref.key``).

    OpenCV runs single-threaded here as in a detect pass: on a dask worker (which does not run the
    pool's worker initialiser) its default thread pool would compete with the other workers' jobs.
    """
    import cv2

    from omnibench.clips.synth.generate import generate_clip
    from omnibench.clips.synth.presets import scene_for

    cv2.setNumThreads(1)
    t0 = time.perf_counter()
    final = Path(clips_cache) / ref.key
    if (final / rundir.CLIP_RECORD).is_file():
        return JobDone(ref.clip_id, "generate", 0, 0.0)
    req = ref.synthetic or {}
    tmp = _temp_dir(final, ref.key[:12])
    try:
        size = tuple(int(v) for v in req["size"].split("x")) if req.get("size") else None
        callback = _progress_callback(progress, ref.clip_id)
        with storage.writing(final, tmp):
            generate_clip(scene_for(req["scene"]), tmp, seed=req["seed"], seconds=req.get("seconds"),
                          fps=req.get("fps"), size=size, progress=callback)
            rundir.seal_job(tmp, {"kind": "generate", "clip_id": ref.clip_id, "key": ref.key},
                            record=rundir.CLIP_RECORD)
            _commit_dir(tmp, final)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return JobDone(ref.clip_id, "generate", 0, time.perf_counter() - t0)


@dataclass(frozen=True)
class JobFailed:
    """A job of a pass that failed while the others went on: which job and why (one line)."""

    job_id: str
    kind: str
    error: str


def detect(job: DetectJob, out_dir: str, progress: Any = None) -> JobDone:
    """Run one detector (and its trackers) over one clip or chunk; write the record tables.

    Raises
    ------
    OmnibenchError
        When the job fails (its one-line description).
    """
    result = detect_pass(ClipPass((SharedPass((job,)),)), [out_dir], progress)[0]
    if isinstance(result, JobFailed):
        raise OmnibenchError(f"detect job {job.title}", result.error)
    return result


def detect_pass(unit: ClipPass, out_dirs: list[str], progress: Any = None) -> list[JobDone | JobFailed]:
    """Run the detect jobs of a pass over their clip or chunk; write one ordinary job folder each.

    The frames are read once for every job (:mod:`omnibench.runner.clip_pass`): the front end
    runs once per frame and distinct front-end settings, a foreground group's model once per
    frame, each job's back end and trackers on its own. The files of each job are those it
    writes alone, with the same detections, tracks and pixel rows. Timing rule
    (``docs/internals.md``, Runner): every job's timing table holds, per frame, the times of
    the stages it used, shared ones included, with ``shared_by`` the number of jobs that used
    that very measurement; ``job.json`` records the pass's wall time as ``seconds``, the job's
    own calls plus its equal share of the shared ones as ``share_seconds``, and the pass's jobs
    as ``shared_pass`` (and ``shared_foreground`` for a foreground group).

    Returns
    -------
    list
        Per job, in ``unit.jobs`` order: :class:`JobDone`, or :class:`JobFailed` for a job that
        raised (the others finish). An error reading the clip raises: every job fails with it; a
        :class:`~omnibench.errors.StorageError` writing a job's folder raises too (the run stops).
    """
    import cv2

    cv2.setNumThreads(1)
    t_start = time.perf_counter()
    first = unit.jobs[0]
    clip = open_ref(first.clip)
    n = min(clip.info.num_frames, first.clip.frames or clip.info.num_frames)
    stop = min(first.stop, n)
    members = run_pass(unit, clip, stop, n, clip.frames(), _progress_callback(progress, unit.key))
    seconds = time.perf_counter() - t_start
    many = len(members) > 1
    pass_ids = [job.job_id for job in unit.jobs] if many else None
    group_of = {job.job_id: [j.job_id for j in g.jobs] for g in unit.groups for job in g.jobs}
    results: list[JobDone | JobFailed] = []
    for member, out_dir in zip(members, out_dirs, strict=True):
        job = member.job
        if member.alive:
            try:
                foreground = group_of[job.job_id] if len(group_of[job.job_id]) > 1 else []
                _write_detect_job(member, Path(out_dir), seconds, tuple(pass_ids or ()), tuple(foreground))
            except StorageError:  # nothing else can be written there either: the run stops
                raise
            except Exception as exc:
                member.fail(exc)
        if member.alive:
            results.append(JobDone(job.job_id, "detect", stop - job.start, seconds))
        else:
            results.append(JobFailed(job.job_id, "detect", member.error))
    return results


def _write_detect_job(member: Member, final: Path, seconds: float, shared_pass: tuple[str, ...],
                      shared_foreground: tuple[str, ...]) -> None:
    """Write one job's tables and seal its folder (atomically)."""
    job = member.job
    tmp = _temp_dir(final, final.name)
    try:
        with storage.writing(final, tmp):
            storage.write_parquet(tmp / rundir.DETECTIONS, member.rec.detection_table())
            storage.write_parquet(tmp / rundir.TIMINGS, member.rec.timing_table())
            storage.write_parquet(tmp / rundir.PIXELS, pd.DataFrame(member.pixel_rows, columns=list(PIXEL_COLUMNS),
                                                                    dtype="int64"))
            for tr_ref, trec in zip(job.trackers, member.track_recs, strict=True):
                storage.write_parquet(tmp / rundir.tracks_file(tr_ref.label), trec.track_table())
                storage.write_parquet(tmp / rundir.tracker_timings_file(tr_ref.label), trec.timing_table())
            size = member.meta.get("image_size")
            periodic = member.meta.get("periodic")
            record = DetectJobRecord(
                job_id=job.job_id, clip_id=job.clip.clip_id, detector=job.detector.label,
                detector_name=job.detector.name, detector_params=job.detector.params,
                trackers=tuple(t.label for t in job.trackers), frames=(job.start, member.stop),
                warmup_start=job.warmup_start, chunk=job.chunk_index,
                has_pixel_labels=member.clip.label_mask is not None, seconds=seconds,
                share_seconds=member.share_seconds, image_size=(int(size[0]), int(size[1])) if size else None,
                periodic=None if periodic is None else bool(periodic),
                shared_pass=shared_pass, shared_foreground=shared_foreground)
            rundir.seal_job(tmp, record.to_json())
            _commit_dir(tmp, final)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def evaluate(job: EvalJob, detect_dirs: list[str], out_dir: str, settings: dict[str, Any]) -> JobDone:
    """Evaluate one clip x detector (and each of its trackers); write the evaluations and match tables."""
    from omnibench.evaluation.api import evaluate_job
    from omnibench.evaluation.pixel import confusion_of_frames
    from omnibench.evaluation.settings import EvaluationSettings

    t0 = time.perf_counter()
    cfg = EvaluationSettings.model_validate(settings)
    clip = open_ref(job.clip)
    tables = rundir.load_detect_tables([Path(d) for d in detect_dirs], [t.label for t in job.trackers])
    record = tables.record
    image_size = record.image_size or clip.info.ref_size
    periodic = record.periodic if record.periodic is not None else clip.info.periodic
    start, stop = clip.info.scored_range
    pixel = confusion_of_frames(tables.pixels, max(start, cfg.warmup_frames), stop) \
        if record.has_pixel_labels else None
    results = []
    for tracker_label in [None] + [t.label for t in job.trackers]:
        tracks = tables.tracks[tracker_label] if tracker_label else None
        timings = tables.timings
        if tracker_label:  # a detector + tracker method is timed by both
            timings = pd.concat([timings, tables.tracker_timings[tracker_label]], ignore_index=True)
        results.append(evaluate_job(clip, tables.detections, tracks, timings, image_size=image_size,
                                    periodic=periodic, settings=cfg, pixel=pixel if tracker_label is None else None,
                                    detector_label=job.detector.label, tracker_label=tracker_label,
                                    detector=job.detector.name, detector_params=job.detector.params))
    final = Path(out_dir)
    tmp = _temp_dir(final, final.name)
    try:
        with storage.writing(final, tmp):
            for k, res in enumerate(results):
                storage.write_parquet(tmp / rundir.matches_file(k), res.match_table())
            write_evaluations(tmp / rundir.EVALUATIONS, results)
            rundir.seal_job(tmp, EvalJobRecord(
                job_id=job.job_id, clip_id=job.clip.clip_id, detector=job.detector.label,
                trackers=tuple(t.label for t in job.trackers), detect_jobs=tuple(job.detect_jobs),
                detect_seconds=tables.detect_seconds, seconds=time.perf_counter() - t0,
                image_size=(int(image_size[0]), int(image_size[1])), periodic=bool(periodic)).to_json())
            _commit_dir(tmp, final)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return JobDone(job.job_id, "evaluate", 0, time.perf_counter() - t0)


TEMP_MARK = ".tmp-"


def _temp_dir(final: Path, name: str) -> Path:
    """A new temporary folder beside ``final`` for a job to write into (a refusal is a StorageError naming it)."""
    storage.make_folder(final.parent)
    try:
        return Path(tempfile.mkdtemp(prefix=temp_prefix(name), dir=final.parent))
    except OSError as exc:
        raise os_error(exc, final.parent, kind=StorageError) from None


def temp_prefix(name: str) -> str:
    """Prefix of the temporary folder a job writes before it is renamed into place (names this process)."""
    return f".{name}{TEMP_MARK}{os.getpid()}-"


def clean_stale_temp(folder: Path) -> list[Path]:
    """Remove the temporary folders under ``folder`` left by processes that are gone (killed jobs); return them."""
    removed = []
    if not Path(folder).is_dir():
        return removed
    for path in sorted(Path(folder).iterdir()):
        if not (path.name.startswith(".") and TEMP_MARK in path.name and path.is_dir()):
            continue
        pid_text = path.name.split(TEMP_MARK, 1)[1].split("-", 1)[0]
        if pid_text.isdigit() and _alive(int(pid_text)):
            continue
        shutil.rmtree(path, ignore_errors=True)
        removed.append(path)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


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


def warm() -> None:
    """Import what a worker's evaluate and combine jobs need (the metric families and their numerical libraries)."""
    from scipy.special import betaincinv, stdtrit  # noqa: F401  (the intervals' quantiles)

    from omnibench import registry
    from omnibench.evaluation import api  # noqa: F401

    registry.metrics.infos()


@dataclass(frozen=True)
class DetectorParts:
    """A detector's part of a run's combination (:func:`combine_detector`): the run's methods of its labels, and
    each clip's ``method label -> MethodEvaluation`` of them."""

    methods: dict[str, Any]
    by_clip: dict[str, dict[str, Any]]


def combine_detector(run_dir: str, job_ids: list[str], settings: dict[str, Any]) -> DetectorParts:
    """One detector's part of a run's combination from the stored evaluations of its evaluate jobs ``job_ids`` (all
    clips, plan order), read once: its labels' run-wide methods (``omnibench.evaluation.api.combine_methods``: the
    detector and its trackers, which reuse its detection-rate cells) and each clip's part of them
    (``combine_clip``), made on the executor while the runner reads the evaluations' labels."""
    from omnibench.evaluation.api import combine_clip, combine_methods
    from omnibench.evaluation.settings import EvaluationSettings

    evaluations = rundir.job_evaluations(Path(run_dir), job_ids)
    parsed = EvaluationSettings.model_validate(settings)
    clips = list(dict.fromkeys(e.clip_id for e in evaluations))
    by_clip = {clip: combine_clip(evaluations, parsed, clip) for clip in clips}
    return DetectorParts(combine_methods(evaluations, parsed), by_clip)


def combine_evaluations(run_dir: str, job_ids: list[str], settings: dict[str, Any], out_dir: str) -> float:
    """Combine the stored evaluations of ``job_ids`` (plan order) under ``settings``; write ``out_dir/metrics.json``.

    A reading's combination (``omnibench.runner.readings``), run on the executor like any job; its
    clip-by-clip part holds only the sections the claims read per clip; returns its seconds.
    """
    from omnibench.evaluation.api import combine
    from omnibench.evaluation.settings import EvaluationSettings
    from omnibench.paper.quantities import BY_CLIP_SECTIONS

    t0 = time.perf_counter()
    evaluations = rundir.job_evaluations(Path(run_dir), job_ids)
    if not evaluations:
        raise OmnibenchError(run_dir, "no evaluation job of the reading finished; nothing to combine")
    result = combine(evaluations, EvaluationSettings.model_validate(settings), by_clip_sections=BY_CLIP_SECTIONS)
    rundir.write_metrics(Path(out_dir), result)
    return time.perf_counter() - t0
