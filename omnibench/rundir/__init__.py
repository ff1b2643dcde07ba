"""The run directory: its layout and version, writing and reading it, resume state and its error messages.

A run directory ``runs/<config-name>-<UTC time>-<config hash 8>/`` holds::

    manifest.json          what ran, with what, where, when (omnibench.manifest.Manifest); extra.phases: the wall
                           and CPU seconds of each phase of the run's last invocation (PhaseTime)
    jobs.json              the detect and evaluate jobs, the clips, the failures, the layout version
    metrics.json           the combined evaluation (omnibench.evaluation.results.RunEvaluation)
    readings.json          the readings of [P] the run made (omnibench.paper.reading_record.ReadingsRecord),
    readings/<id>/         each reading's metrics.json; a re-run reading's own run directory
    jobs/<job_id>/         one folder per finished job, placed whole (job.json last):
        detect jobs:       detections.parquet, timings.parquet (frame, stage, ms, shared_by), pixels.parquet,
                           tracks-<tracker>.parquet, timings-<tracker>.parquet
        evaluate jobs:     evaluation.json, matches-<k>.parquet (k = 0: the detector alone,
                           k = 1, 2 ...: its trackers in jobs.json order)
    job.json records the SHA-256, size and (Parquet) row count of every other file of its folder;
    a cached or placed job is verified against them before it is reused.
    report.html, summary.md, figures/   the report (omnibench.reporting)
    gallery/                             failure-case pages and their crops (docs/gallery.md)

The JSON files are typed records (:mod:`omnibench.rundir.records`): the runner builds and
writes them through this package, reporting, the gate and resume read them back through
:class:`RunDirectory`; nothing here computes a result.
"""

from __future__ import annotations

import hashlib
import os
import shutil
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow.parquet as pq
import pydantic

from omnibench import storage
from omnibench.clips.loader import open_source, open_source_frames
from omnibench.clips.model import Clip, ClipInfo
from omnibench.config import Config, LoadedConfig, validate_mapping, validation_error, with_references
from omnibench.containment import Reference, expand, expand_tree, inside, plain_name, relative_inside
from omnibench.errors import OmnibenchError, StorageError, os_error
from omnibench.evaluation.results import METRICS_FILE, RunEvaluation
from omnibench.evaluation.stored import read_evaluations
from omnibench.manifest import Manifest
from omnibench.outputs import claim_output
from omnibench.paper.reading_record import READINGS_FILE, ReadingsRecord
from omnibench.rundir.records import (
    ClipEntry,
    DetectEntry,
    DetectJobRecord,
    EvalJobEntry,
    EvalJobRecord,
    Failure,
    JobIndex,
)
from omnibench.storage import safe_label

__all__ = ["ALREADY_A_RUN", "CLIP_RECORD", "DETECTIONS", "EVALUATIONS", "JOBS_DIR", "JOBS_INDEX", "JOB_LAYOUT_VERSION",
           "JOB_META", "LAYOUT_VERSION", "MANIFEST", "METRICS", "NOT_A_RUN", "NOT_FINISHED", "PIXELS", "TIMINGS",
           "UNFINISHED", "ClipEntry", "DetectEntry", "DetectJobRecord", "DetectTables", "EvalJobEntry",
           "EvalJobRecord", "Failure", "JobIndex", "RunDirectory", "TrackTables", "is_finished_job", "is_run", "job_dir",
           "job_evaluations", "job_problem", "load_detect_tables", "load_track_tables", "matches_file", "place_job", "read_detect_record",
           "require_complete",
           "require_finished", "require_new", "require_run", "resume_config", "seal_job", "tracker_timings_file",
           "tracks_file", "write_index", "write_metrics"]

#: Version of the run-directory layout, written into ``jobs.json`` (runs without one are layout 1).
LAYOUT_VERSION = 1
#: Version of a job folder's layout; part of every job identity, so a cache written by an older layout is never
#: mistaken for a finished job.
JOB_LAYOUT_VERSION = 5

MANIFEST = "manifest.json"
JOBS_INDEX = "jobs.json"
METRICS = METRICS_FILE
JOBS_DIR = "jobs"
JOB_META = "job.json"
DETECTIONS = "detections.parquet"
TIMINGS = "timings.parquet"
PIXELS = "pixels.parquet"
#: The file record of a cached synthetic clip (its files' SHA-256, size and row counts; written last).
CLIP_RECORD = "files.json"
EVALUATIONS = "evaluation.json"

NOT_A_RUN = "not a run directory (no manifest.json)"
NOT_FINISHED = "the run has no metrics.json (not finished? resume it with omnibench run --resume)"
UNFINISHED = "the run is not finished (status {status!r}; resume it with omnibench run --resume)"
ALREADY_A_RUN = "already holds a run (finish it with --resume, or choose another --run-dir)"


#: Offset between the track ids of consecutive chunks of one clip (chunk ``k``'s ids are shifted by ``k`` times it).
CHUNK_ID_STRIDE = 1_000_000


def tracks_file(tracker: str) -> str:
    """File name of a tracker's track table in a detect job."""
    return f"tracks-{safe_label(tracker)}.parquet"


def tracker_timings_file(tracker: str) -> str:
    """File name of a tracker's timing table in a detect job."""
    return f"timings-{safe_label(tracker)}.parquet"


def matches_file(k: int) -> str:
    """File name of an evaluate job's k-th match table (0: the detector alone)."""
    return f"matches-{k}.parquet"


def is_run(path: Path) -> bool:
    """True when ``path`` holds a run (its manifest)."""
    return (Path(path) / MANIFEST).is_file()


def require_run(path: Path) -> Path:
    """``path`` when it is a run directory, else the one-line error."""
    if not is_run(path):
        raise OmnibenchError(str(path), NOT_A_RUN)
    return Path(path)


def require_finished(path: Path) -> Path:
    """``path`` when it is a finished run directory (manifest and metrics), else the one-line error."""
    require_run(path)
    if not (Path(path) / METRICS).is_file():
        raise OmnibenchError(str(path), NOT_FINISHED)
    return Path(path)


def require_complete(path: Path) -> Path:
    """``path`` when its run ended (manifest status ``finished`` or ``failed``, metrics written), else the error."""
    require_finished(path)
    status = Manifest.load(path).status
    if status not in ("finished", "failed"):
        raise OmnibenchError(str(Path(path) / MANIFEST), UNFINISHED.format(status=status))
    return Path(path)


def require_new(path: Path, inputs: Iterable[str | Path | None] = ()) -> Path:
    """``path`` when no run is there yet and nothing else either (absent, or an empty folder), and it is none of
    ``inputs`` (the rule of :mod:`omnibench.outputs`; a run directory is never replaced), else the error."""
    path = Path(path)
    if is_run(path):
        raise OmnibenchError(str(path), ALREADY_A_RUN)
    return claim_output(path, "a run directory", kind="folder", inputs=inputs, option=None,
                        hint="choose an empty or new --run-dir")


def resume_config(run_dir: Path) -> LoadedConfig:
    """The config a run directory was started with (from its manifest), to resume it.

    The manifest records the config as written: a value that came from the environment (``${VAR}``) is
    taken from the environment again, now.
    """
    m = Manifest.load(require_run(run_dir))
    if not isinstance(m.config, dict) or not m.config:
        raise OmnibenchError(str(Path(run_dir) / MANIFEST), "holds no config to resume")
    raw, refs = recorded_config(m.config, str(Path(run_dir) / MANIFEST))
    return with_references(validate_mapping(raw, source=m.config_source, base_dir=m.config_dir), refs)


def recorded_config(record: dict[str, Any], where: str) -> tuple[dict[str, Any], tuple[Reference, ...]]:
    """A recorded config (``manifest.json``) with its ``${VAR}`` references taken from the environment again."""
    def missing(key: str, name: str) -> str:
        raise OmnibenchError(f"{where}: config.{key}", f"environment variable {name} is not set (the run recorded "
                                                        "it by name; set it again to read the run)")

    return expand_tree(record, missing)


def job_dir(run_dir: Path, job_id: str) -> Path:
    """The folder of a job in a run directory.

    Raises
    ------
    OmnibenchError
        Naming ``jobs.json`` when ``job_id`` is not a plain folder name or its folder leads out of ``jobs/``
        (a link): no path read from a run-directory file leaves the run directory.
    """
    jobs = Path(run_dir) / JOBS_DIR
    folder = jobs / job_id if plain_name(job_id) else None
    if folder is None or not inside(folder, jobs, strict=True):
        raise OmnibenchError(str(Path(run_dir) / JOBS_INDEX), f"job {job_id!r} is not a folder of the run's jobs/ "
                                                               "(refused: it leads outside the run directory)")
    return folder


def is_finished_job(folder: Path) -> bool:
    """True when a job folder is complete (its ``job.json`` is written last)."""
    return (Path(folder) / JOB_META).is_file()


def _file_record(path: Path) -> dict[str, Any]:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    record: dict[str, Any] = {"sha256": digest.hexdigest(), "bytes": path.stat().st_size}
    if path.suffix == ".parquet":
        record["rows"] = pq.read_metadata(path).num_rows
    return record


def seal_job(folder: Path, meta: dict[str, Any], record: str = JOB_META) -> Path:
    """Write ``record`` (``meta`` plus the record of every other file under ``folder``), last."""
    folder = Path(folder)
    files = {p.relative_to(folder).as_posix(): _file_record(p) for p in sorted(folder.rglob("*"))
             if p.is_file() and p.name != record}
    return storage.write_json(folder / record, {**meta, "files": files})


def job_problem(folder: Path, record: str = JOB_META) -> str | None:
    """Why a finished job (or cached clip) folder cannot be trusted (a file missing, changed or truncated, per its
    ``record``), or None when it can."""
    folder = Path(folder)
    try:
        meta = storage.read_json(folder / record, "file record")
    except OmnibenchError as exc:
        return exc.what
    files = meta.get("files") if isinstance(meta, dict) else None
    if not isinstance(files, dict) or not files:
        return f"{record} records no file checksums"
    for name, expected in sorted(files.items()):
        if not relative_inside(name):
            return f"{record} names a file outside its folder ({name!r})"
        path = folder / name
        if not path.is_file():
            return f"{name} is missing"
        try:
            actual = _file_record(path)
        except Exception as exc:  # an unreadable Parquet footer is a corrupt file
            return f"{name} is unreadable ({type(exc).__name__})"
        for key in ("bytes", "rows", "sha256"):
            if key in expected and actual.get(key) != expected[key]:
                return f"{name}: {key} {actual.get(key)} != recorded {expected[key]}" if key != "sha256" \
                    else f"{name}: SHA-256 differs from the recorded one"
    return None


def place_job(src: Path, dst: Path) -> None:
    """Place a finished job folder (from the cache) into a run directory as a copy, atomically.

    A copy, never a hard link: editing or truncating a run's file must not change the cache. An error of
    the operating system (a full disk, permissions) is a :class:`~omnibench.errors.StorageError` naming
    ``dst``, with nothing of the copy left behind.
    """
    if dst.is_dir():
        return
    storage.make_folder(dst.parent)
    tmp = dst.parent / f".{dst.name}.tmp-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        with storage.writing(dst, tmp):
            shutil.copytree(src, tmp, copy_function=_copy_file)
            try:
                os.rename(tmp, dst)
            except OSError:
                if not dst.is_dir():
                    raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _copy_file(src: str, dst: str) -> None:
    """``shutil.copy2``, its OS error raised at once (``copytree`` would gather it into a list)."""
    try:
        shutil.copy2(src, dst)
    except OSError as exc:
        raise os_error(exc, dst, kind=StorageError) from None


def write_index(run_dir: Path, *, detect: list[DetectEntry], evaluate: list[EvalJobEntry], clips: list[ClipEntry],
                failures: list[Failure]) -> Path:
    """Write ``jobs.json`` (a :class:`JobIndex` of this layout): the jobs in plan order, the clips, the failures."""
    index = JobIndex(detect=tuple(detect), evaluate=tuple(evaluate), clips=tuple(clips), failures=tuple(failures),
                     layout=LAYOUT_VERSION)
    return storage.write_json(Path(run_dir) / JOBS_INDEX, index.to_json())


def write_metrics(run_dir: Path, evaluation: RunEvaluation) -> Path:
    """Write ``metrics.json``."""
    return evaluation.save(Path(run_dir) / METRICS)


def job_evaluations(run_dir: Path, job_ids: list[str], match_tables: bool = False, counts: bool = True) -> list[Any]:
    """The stored job evaluations of the finished evaluate jobs among ``job_ids``, in that order; without their
    per-frame match tables unless ``match_tables`` (each job folder's ``matches-<k>.parquet`` holds them), and
    without their families' counts when not ``counts`` (``omnibench.evaluation.stored.read_evaluations``)."""
    out: list[Any] = []
    for job_id in job_ids:
        path = job_dir(run_dir, job_id) / EVALUATIONS
        if path.is_file():
            out.extend(read_evaluations(path, match_tables=match_tables, counts=counts))
    return out


def read_detect_record(folder: Path) -> DetectJobRecord:
    """The ``job.json`` of a finished detect job folder."""
    path = Path(folder) / JOB_META
    return DetectJobRecord.from_json(storage.read_json(path, "job record"), where=str(path))


@dataclass(frozen=True)
class DetectTables:
    """The tables of a clip x detector's detect chunks, concatenated in chunk order.

    Parameters
    ----------
    detections, timings, pixels : DataFrame
        The detector's detection, stage-time and pixel-confusion tables.
    tracks, tracker_timings : dict
        Tracker label -> its track table (chunk-distinct track ids) and its timing table.
    record : DetectJobRecord
        The first chunk's ``job.json`` (image size, periodicity, pixel labels are the same in every chunk).
    detect_seconds : float
        Summed wall time of the chunks.
    """

    detections: pd.DataFrame
    timings: pd.DataFrame
    pixels: pd.DataFrame
    record: DetectJobRecord
    detect_seconds: float
    tracks: dict[str, pd.DataFrame] = field(default_factory=dict)
    tracker_timings: dict[str, pd.DataFrame] = field(default_factory=dict)


def load_detect_tables(job_dirs: list[Path], tracker_labels: list[str]) -> DetectTables:
    """Concatenate the tables of a clip's detect chunks (in chunk order)."""
    records = [read_detect_record(Path(d)) for d in job_dirs]
    tables = DetectTables(
        detections=pd.concat([pd.read_parquet(Path(d) / DETECTIONS) for d in job_dirs], ignore_index=True),
        timings=pd.concat([pd.read_parquet(Path(d) / TIMINGS) for d in job_dirs], ignore_index=True),
        pixels=pd.concat([pd.read_parquet(Path(d) / PIXELS) for d in job_dirs], ignore_index=True),
        record=records[0], detect_seconds=sum(r.seconds for r in records))
    for label in tracker_labels:
        tables.tracks[label] = _track_table(job_dirs, records, label)
        tables.tracker_timings[label] = pd.concat(
            [pd.read_parquet(Path(d) / tracker_timings_file(label)) for d in job_dirs], ignore_index=True)
    return tables


def _track_table(job_dirs: list[Path], records: list[DetectJobRecord], label: str,
                 columns: list[str] | None = None) -> pd.DataFrame:
    """A tracker's track table over a clip's detect chunks, chunk-distinct track ids (only ``columns`` when given,
    among them ``track_id``)."""
    parts = [pd.read_parquet(Path(d) / tracks_file(label), columns=columns) for d in job_dirs]
    # chunks restart ids; keep them distinct (64-bit, and a wider stride if a chunk holds a million ids)
    top = max((int(t["track_id"].max()) for t in parts if len(t)), default=0)
    stride = CHUNK_ID_STRIDE if top < CHUNK_ID_STRIDE else top + 1
    for r, t in zip(records, parts, strict=True):
        t["track_id"] = t["track_id"].astype("int64") + r.chunk * stride
    return pd.concat(parts, ignore_index=True)


@dataclass(frozen=True)
class TrackTables:
    """The detection table and the track tables of a clip x detector's detect chunks, concatenated in chunk order,
    with only the columns asked for (:func:`load_track_tables`).

    Parameters
    ----------
    detections : DataFrame
        The detector's detections.
    tracks : dict
        Tracker label -> its track table (chunk-distinct track ids, as :class:`DetectTables` gives them).
    """

    detections: pd.DataFrame
    tracks: dict[str, pd.DataFrame]


def load_track_tables(job_dirs: list[Path], tracker_labels: list[str], detection_columns: list[str],
                      track_columns: list[str]) -> TrackTables:
    """The detections and tracks of a clip's detect chunks (in chunk order), only the columns named: the tables of
    :func:`load_detect_tables` without its stage-time, pixel and tracker-time tables, for what reads positions
    alone (the report's tracking section); the track tables hold ``track_id`` too."""
    track_columns = list(dict.fromkeys([*track_columns, "track_id"]))
    records = [read_detect_record(Path(d)) for d in job_dirs]
    detections = pd.concat([pd.read_parquet(Path(d) / DETECTIONS, columns=detection_columns) for d in job_dirs],
                           ignore_index=True)
    return TrackTables(detections, {label: _track_table(job_dirs, records, label, track_columns)
                                    for label in tracker_labels})


class RunDirectory:
    """A finished run directory, opened for reading (reports, comparisons, overlays, the gate, notebooks).

    Parameters
    ----------
    path : str or Path
        The run directory.

    Raises
    ------
    OmnibenchError
        When ``manifest.json`` or ``metrics.json`` is missing, or the layout is newer than this omnibench's.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = require_finished(Path(path))
        layout = self.jobs.layout
        if layout > LAYOUT_VERSION:
            raise OmnibenchError(str(self.path / JOBS_INDEX), f"run-directory layout {layout} is newer than this "
                                                              f"omnibench reads ({LAYOUT_VERSION})")

    @cached_property
    def manifest(self) -> Manifest:
        """``manifest.json`` (the config as written, a mapping under ``config``; typed: :attr:`config`)."""
        return Manifest.load(self.path)

    @cached_property
    def evaluation(self) -> RunEvaluation:
        """The stored evaluation (``metrics.json``)."""
        return RunEvaluation.load(self.path / METRICS)

    @cached_property
    def readings(self) -> ReadingsRecord | None:
        """``readings.json``: the readings of [P] the run made, None when it made none."""
        return ReadingsRecord.load(self.path) if (self.path / READINGS_FILE).is_file() else None

    def reading_evaluation(self, reading_id: str) -> RunEvaluation:
        """The combined metrics of one reading the run made (the run's own for the default and level readings)."""
        record = self.readings
        if record is None:
            raise OmnibenchError(str(self.path), "the run made no reading (no readings.json)")
        try:
            result = record.get(reading_id)
        except KeyError as exc:
            raise OmnibenchError(str(self.path / READINGS_FILE), str(exc.args[0])) from None
        if result.metrics is None:
            raise OmnibenchError(str(self.path / READINGS_FILE), f"reading {reading_id!r} failed: {result.reason}")
        return RunEvaluation.load(self.path / result.metrics)

    @cached_property
    def jobs(self) -> JobIndex:
        """``jobs.json`` (no jobs, layout 1, when the run directory has none)."""
        path = self.path / JOBS_INDEX
        if not path.is_file():
            return JobIndex()
        return JobIndex.from_json(storage.read_json(path, "job index"), where=str(path))

    @cached_property
    def config(self) -> Config:
        """The config the run was started with, validated.

        Taken as recorded (``${VAR}`` texts kept, so a report shows them by name); when a number or a flag was
        given by a variable, the recorded config is validated with its variables taken from the environment again.
        """
        where = str(self.path / MANIFEST)
        try:
            return Config.model_validate(self.manifest.config)
        except pydantic.ValidationError as exc:
            first = exc
        raw, refs = recorded_config(self.manifest.config, where)
        if refs:
            try:
                return Config.model_validate(raw)
            except pydantic.ValidationError:
                pass
        raise validation_error(first, where) from None

    @property
    def config_mapping(self) -> dict[str, Any]:
        """The config as ``manifest.json`` records it: as written, ``${VAR}`` kept (shown in reports)."""
        return dict(self.manifest.config)

    @property
    def failures(self) -> list[Failure]:
        """The jobs that did not finish (``jobs.json``; a run stopped before it wrote one: its manifest)."""
        if self.jobs.failures:
            return list(self.jobs.failures)
        stored = self.manifest.extra.get("failures", [])
        return [Failure.from_json(f) for f in stored if isinstance(f, dict)] if isinstance(stored, list) else []

    @property
    def name(self) -> str:
        """The run's name (config name, else the directory name)."""
        return self.config.name or self.path.name

    def detector_components(self) -> dict[str, str]:
        """Detector label -> registered name, in config order."""
        return {d.display_label: d.name for d in self.config.detectors}

    def eval_jobs(self) -> list[EvalJobEntry]:
        """The evaluate jobs, in plan order."""
        return list(self.jobs.evaluate)

    def eval_job(self, clip_id: str, detector: str) -> EvalJobEntry:
        """The evaluate job of one clip x detector."""
        for entry in self.eval_jobs():
            if entry.clip_id == clip_id and entry.detector == detector:
                return entry
        known = sorted({(e.clip_id, e.detector) for e in self.eval_jobs()})
        raise OmnibenchError(str(self.path), f"no job for clip {clip_id!r} and detector {detector!r} "
                                             f"(jobs: {', '.join(f'{c} x {d}' for c, d in known) or 'none'})")

    def eval_record(self, entry: EvalJobEntry) -> EvalJobRecord:
        """``jobs/<job_id>/job.json`` of an evaluate job."""
        path = job_dir(self.path, entry.job_id) / JOB_META
        return EvalJobRecord.from_json(storage.read_json(path, "job record"), where=str(path))

    def image_size(self, entry: EvalJobEntry) -> tuple[tuple[int, int], bool]:
        """Processing size ``(w, h)`` and periodicity of a job's tables."""
        record = self.eval_record(entry)
        return record.image_size, record.periodic

    def detections(self, entry: EvalJobEntry) -> pd.DataFrame:
        """The detection table of a clip x detector (chunks concatenated)."""
        return self.detect_tables(entry, []).detections

    def tracks(self, entry: EvalJobEntry, tracker: str) -> pd.DataFrame:
        """The track table of one tracker on a clip x detector (chunk-distinct track ids)."""
        if tracker not in entry.trackers:
            raise OmnibenchError(str(self.path), f"tracker {tracker!r} did not run on detector {entry.detector!r} "
                                                 f"(trackers: {', '.join(entry.trackers) or 'none'})")
        return self.detect_tables(entry, [tracker]).tracks[tracker]

    def matches(self, entry: EvalJobEntry, tracker: str | None = None,
                columns: list[str] | None = None) -> pd.DataFrame:
        """The evaluation's per-frame match table of the detector alone or of one of its trackers (only
        ``columns`` when given)."""
        k = 0 if tracker is None else 1 + entry.trackers.index(tracker)
        path = job_dir(self.path, entry.job_id) / matches_file(k)
        if not path.is_file():
            raise OmnibenchError(str(path), "match table not found")
        return pd.read_parquet(path, columns=columns)

    def clip_entry(self, clip_id: str) -> ClipEntry:
        """The ``jobs.json`` entry of a clip (kind, path, format)."""
        for c in self.jobs.clips:
            if c.clip_id == clip_id:
                return c
        known = ", ".join(c.clip_id for c in self.jobs.clips) or "none"
        raise OmnibenchError(str(self.path), f"no clip {clip_id!r} in this run (clips: {known})")

    def clip_path(self, entry: ClipEntry) -> Path:
        """Where a clip's files are: its ``jobs.json`` path, with a ``${VAR}`` it records by name taken from the
        environment again (a relative result from the config's folder)."""
        if "${" not in entry.path:
            return Path(entry.path)

        def missing(name: str) -> str:
            raise OmnibenchError(str(self.path / JOBS_INDEX), f"clip {entry.clip_id!r}: environment variable {name} "
                                 "is not set (the run recorded the clip's path by name; set it again, or pass the "
                                 "clip's path)")

        target = Path(expand(entry.path, missing)).expanduser()
        return target if target.is_absolute() else Path(self.manifest.config_dir) / target

    def open_clip(self, clip_id: str, path: str | Path | None = None) -> Clip:
        """Open a clip of the run (frames and ground truth), or the clip at ``path`` under that id.

        A clip of the run is read once per :class:`RunDirectory` (the report's sections share it); one at
        ``path`` every time.

        Raises
        ------
        OmnibenchError
            When the clip's files are gone (a synthetic clip whose cache was cleared).
        """
        if path is None:
            if clip_id not in self._clips:
                self._clips[clip_id] = self._open_clip(clip_id, None)
            return self._clips[clip_id]
        return self._open_clip(clip_id, path)

    def clip_frames(self, clip_id: str) -> Clip:
        """The info and frames of a clip of the run, its annotation left unread where its format allows.

        The clip :meth:`open_clip` has read when it has (a :class:`RunDirectory` reads each once); else a native
        clip's info and frames alone, from the head of its annotation file
        (:func:`omnibench.clips.loader.open_source_frames`: empty ground truth, the same info and frames, a
        millisecond instead of reading every object row); a clip of any other format in full. For what needs the
        frames or the camera only (the report's failure-case crops and clip facts).

        Raises
        ------
        OmnibenchError
            As :meth:`open_clip`.
        """
        if clip_id in self._clips:
            return self._clips[clip_id]
        if clip_id not in self._frames:
            self._frames[clip_id] = self._open_clip(clip_id, None, open_source_frames)
        return self._frames[clip_id]

    def clip_info(self, clip_id: str) -> ClipInfo:
        """The info of a clip of the run (:meth:`clip_frames`: its annotation left unread where it can be)."""
        return self.clip_frames(clip_id).info

    @cached_property
    def _clips(self) -> dict[str, Clip]:
        return {}

    @cached_property
    def _frames(self) -> dict[str, Clip]:
        return {}

    def _open_clip(self, clip_id: str, path: str | Path | None,
                   opener: Callable[[str, str | Path, str | None, str], Clip] = open_source) -> Clip:
        entry = self.clip_entry(clip_id)
        target = Path(path) if path is not None else self.clip_path(entry)
        if not target.exists():
            raise OmnibenchError(str(target), f"the files of clip {clip_id!r} are gone (regenerate with omnibench run "
                                              f"--resume, or pass the clip's path)")
        kind = entry.kind if path is None else ("manifest" if target.suffix in (".yaml", ".yml") else "path")
        return opener("manifest" if kind == "manifest" else "path", target,
                      entry.format if path is None else None, clip_id)

    def detect_tables(self, entry: EvalJobEntry, trackers: list[str]) -> DetectTables:
        """The detect-job tables of a clip x detector (:func:`load_detect_tables`)."""
        return load_detect_tables(self._finished_detect_dirs(entry), trackers)

    def track_tables(self, entry: EvalJobEntry, trackers: list[str], detection_columns: list[str],
                     track_columns: list[str]) -> TrackTables:
        """The detections and tracks of a clip x detector, only the columns named (:func:`load_track_tables`)."""
        return load_track_tables(self._finished_detect_dirs(entry), trackers, detection_columns, track_columns)

    def _finished_detect_dirs(self, entry: EvalJobEntry) -> list[Path]:
        dirs = [job_dir(self.path, j) for j in entry.detect_jobs]
        missing = [d for d in dirs if not is_finished_job(d)]
        if missing:
            raise OmnibenchError(str(missing[0]), "detect job output not found")
        return dirs
