"""The records of a run directory's JSON files, as typed values written and read by one codec each.

``jobs.json`` is a :class:`JobIndex` (its :class:`DetectEntry`, :class:`EvalJobEntry`,
:class:`ClipEntry` and :class:`Failure` rows); a finished job's ``job.json`` is a
:class:`DetectJobRecord` or an :class:`EvalJobRecord`. The runner builds these values and
writes them with ``to_json``; reporting, the gate and resume read them back with
``from_json``, so a field is named in one place (layout: ``docs/internals.md``, Run directory).
A malformed file is one :class:`~omnibench.errors.OmnibenchError` naming it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from omnibench.containment import plain_name
from omnibench.errors import OmnibenchError

__all__ = ["ClipEntry", "DetectEntry", "DetectJobRecord", "EvalJobEntry", "EvalJobRecord", "Failure", "JobIndex",
           "malformed"]


def malformed(where: str, exc: Exception) -> OmnibenchError:
    """The one-line error of a run-directory file whose fields do not read."""
    detail = f"missing field {exc.args[0]!r}" if isinstance(exc, KeyError) else str(exc)
    return OmnibenchError(where, f"malformed run-directory record: {detail}")


def _size(value: Any) -> tuple[int, int] | None:
    return (int(value[0]), int(value[1])) if value else None


@dataclass(frozen=True)
class Failure:
    """A job that did not finish: where and why (``jobs.json`` ``failures``, the manifest's ``extra``)."""

    job: str
    clip: str
    component: str
    error: str

    def to_json(self) -> dict[str, Any]:
        return {"job": self.job, "clip": self.clip, "component": self.component, "error": self.error}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Failure:
        return cls(job=str(data.get("job", "")), clip=str(data.get("clip", "")),
                   component=str(data.get("component", "")), error=str(data.get("error", "")))


@dataclass(frozen=True)
class DetectEntry:
    """One detect job of ``jobs.json``: a chunk of a clip through a detector and its trackers."""

    job_id: str
    clip_id: str
    detector: str
    trackers: tuple[str, ...]
    chunk: int

    def to_json(self) -> dict[str, Any]:
        return {"job_id": self.job_id, "clip_id": self.clip_id, "detector": self.detector,
                "trackers": list(self.trackers), "chunk": self.chunk}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> DetectEntry:
        return cls(job_id=str(data["job_id"]), clip_id=str(data["clip_id"]), detector=str(data["detector"]),
                   trackers=tuple(str(t) for t in data.get("trackers", [])), chunk=int(data.get("chunk", 0)))


@dataclass(frozen=True)
class EvalJobEntry:
    """One evaluate job of ``jobs.json``: a clip x detector and the trackers that ran on it.

    ``detector`` is the detector's label, ``detector_name`` its registered name (runs written
    before the name was recorded give the label for both).
    """

    job_id: str
    clip_id: str
    detector: str
    detector_name: str
    trackers: tuple[str, ...]
    detect_jobs: tuple[str, ...]

    def to_json(self) -> dict[str, Any]:
        return {"job_id": self.job_id, "clip_id": self.clip_id, "detector": self.detector,
                "detector_name": self.detector_name, "trackers": list(self.trackers),
                "detect_jobs": list(self.detect_jobs)}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> EvalJobEntry:
        detector = str(data["detector"])
        return cls(job_id=str(data["job_id"]), clip_id=str(data["clip_id"]), detector=detector,
                   detector_name=str(data.get("detector_name", detector)),
                   trackers=tuple(str(t) for t in data.get("trackers", [])),
                   detect_jobs=tuple(str(j) for j in data.get("detect_jobs", [])))


@dataclass(frozen=True)
class ClipEntry:
    """One clip of ``jobs.json``: its id, how it was opened (``synthetic``, ``manifest``, ``path``), its files."""

    clip_id: str
    kind: str
    path: str
    format: str | None

    def to_json(self) -> dict[str, Any]:
        return {"clip_id": self.clip_id, "kind": self.kind, "path": self.path, "format": self.format}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> ClipEntry:
        fmt = data.get("format")
        return cls(clip_id=str(data["clip_id"]), kind=str(data["kind"]), path=str(data["path"]),
                   format=None if fmt is None else str(fmt))


@dataclass(frozen=True)
class JobIndex:
    """``jobs.json``: the jobs in plan order, the clips, the failures and the layout version."""

    detect: tuple[DetectEntry, ...] = ()
    evaluate: tuple[EvalJobEntry, ...] = ()
    clips: tuple[ClipEntry, ...] = ()
    failures: tuple[Failure, ...] = ()
    layout: int = 1

    def to_json(self) -> dict[str, Any]:
        return {"detect": [e.to_json() for e in self.detect], "evaluate": [e.to_json() for e in self.evaluate],
                "clips": [c.to_json() for c in self.clips], "failures": [f.to_json() for f in self.failures],
                "layout": self.layout}

    @classmethod
    def from_json(cls, data: Any, where: str) -> JobIndex:
        """Read a ``jobs.json`` mapping (a run directory without one is layout 1 with no jobs)."""
        if not isinstance(data, dict):
            raise OmnibenchError(where, f"a job index is a JSON object, not {type(data).__name__}")
        try:
            index = cls(detect=tuple(DetectEntry.from_json(e) for e in data.get("detect", [])),
                        evaluate=tuple(EvalJobEntry.from_json(e) for e in data.get("evaluate", [])),
                        clips=tuple(ClipEntry.from_json(c) for c in data.get("clips", [])),
                        failures=tuple(Failure.from_json(f) for f in data.get("failures", [])),
                        layout=int(data.get("layout", 1)))
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise malformed(where, exc) from None
        for job_id in index.job_ids():
            if not plain_name(job_id):
                raise OmnibenchError(where, f"job id {job_id!r} is not a plain folder name of jobs/ (refused: it "
                                            "leads outside the run directory)")
        return index

    def job_ids(self) -> list[str]:
        """Every job id the index names (detect jobs, evaluate jobs and the detect jobs of each), in order."""
        return [*(e.job_id for e in self.detect),
                *(i for e in self.evaluate for i in (e.job_id, *e.detect_jobs))]


@dataclass(frozen=True)
class DetectJobRecord:
    """A detect job's ``job.json`` (without the file checksums :func:`omnibench.rundir.seal_job` adds).

    Parameters
    ----------
    job_id, clip_id, detector, detector_name : str
        The job, its clip, the detector's label and registered name.
    detector_params : dict
        The detector's validated parameters.
    trackers : tuple of str
        Labels of the trackers that ran on its detections.
    frames : tuple of int
        Half-open range of the frames the job wrote.
    warmup_start : int
        First frame the job processed (its warm-up precedes ``frames``).
    chunk : int
        Index of the job's chunk of the clip (track ids restart per chunk).
    has_pixel_labels : bool
        The clip has label images (the pixel table is filled).
    seconds, share_seconds : float
        The job's wall time, and its share of the stages shared with other jobs of its pass.
    image_size : tuple of int or None
        Processing size ``(width, height)``.
    periodic : bool or None
        x wraps (equirectangular frames).
    shared_pass, shared_foreground : tuple of str
        The jobs of its pass over the clip, and those sharing its foreground, when shared.
    """

    job_id: str
    clip_id: str
    detector: str
    detector_name: str
    detector_params: dict[str, Any]
    trackers: tuple[str, ...]
    frames: tuple[int, int]
    warmup_start: int
    chunk: int
    has_pixel_labels: bool
    seconds: float
    share_seconds: float
    image_size: tuple[int, int] | None
    periodic: bool | None
    shared_pass: tuple[str, ...] = ()
    shared_foreground: tuple[str, ...] = ()
    status: str = "finished"

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {
            "kind": "detect", "job_id": self.job_id, "clip_id": self.clip_id, "detector": self.detector,
            "detector_name": self.detector_name, "detector_params": self.detector_params,
            "trackers": list(self.trackers), "frames": list(self.frames), "warmup_start": self.warmup_start,
            "chunk": self.chunk, "has_pixel_labels": self.has_pixel_labels, "seconds": self.seconds,
            "share_seconds": self.share_seconds,
            "image_size": None if self.image_size is None else list(self.image_size), "periodic": self.periodic,
            "status": self.status}
        if self.shared_pass:
            data["shared_pass"] = list(self.shared_pass)
        if self.shared_foreground:
            data["shared_foreground"] = list(self.shared_foreground)
        return data

    @classmethod
    def from_json(cls, data: Any, where: str) -> DetectJobRecord:
        if not isinstance(data, dict) or data.get("kind") != "detect":
            raise OmnibenchError(where, "not the record of a detect job")
        try:
            periodic = data.get("periodic")
            return cls(job_id=str(data["job_id"]), clip_id=str(data["clip_id"]), detector=str(data["detector"]),
                       detector_name=str(data["detector_name"]), detector_params=dict(data["detector_params"]),
                       trackers=tuple(str(t) for t in data["trackers"]),
                       frames=(int(data["frames"][0]), int(data["frames"][1])),
                       warmup_start=int(data["warmup_start"]), chunk=int(data["chunk"]),
                       has_pixel_labels=bool(data["has_pixel_labels"]), seconds=float(data["seconds"]),
                       share_seconds=float(data.get("share_seconds", 0.0)), image_size=_size(data.get("image_size")),
                       periodic=None if periodic is None else bool(periodic),
                       shared_pass=tuple(str(j) for j in data.get("shared_pass", [])),
                       shared_foreground=tuple(str(j) for j in data.get("shared_foreground", [])),
                       status=str(data.get("status", "finished")))
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise malformed(where, exc) from None


@dataclass(frozen=True)
class EvalJobRecord:
    """An evaluate job's ``job.json`` (without the file checksums).

    ``detect_seconds`` is the summed wall time of its detect jobs, ``seconds`` its own.
    """

    job_id: str
    clip_id: str
    detector: str
    trackers: tuple[str, ...]
    detect_jobs: tuple[str, ...]
    detect_seconds: float
    seconds: float
    image_size: tuple[int, int]
    periodic: bool
    status: str = "finished"

    def to_json(self) -> dict[str, Any]:
        return {"kind": "evaluate", "job_id": self.job_id, "clip_id": self.clip_id, "detector": self.detector,
                "trackers": list(self.trackers), "detect_jobs": list(self.detect_jobs),
                "detect_seconds": self.detect_seconds, "seconds": self.seconds, "status": self.status,
                "image_size": list(self.image_size), "periodic": self.periodic}

    @classmethod
    def from_json(cls, data: Any, where: str) -> EvalJobRecord:
        if not isinstance(data, dict) or data.get("kind") != "evaluate":
            raise OmnibenchError(where, "not the record of an evaluate job")
        try:
            size = _size(data["image_size"])
            if size is None:
                raise ValueError("no image_size recorded")
            return cls(job_id=str(data["job_id"]), clip_id=str(data["clip_id"]), detector=str(data["detector"]),
                       trackers=tuple(str(t) for t in data["trackers"]),
                       detect_jobs=tuple(str(j) for j in data["detect_jobs"]),
                       detect_seconds=float(data["detect_seconds"]), seconds=float(data["seconds"]),
                       image_size=size, periodic=bool(data["periodic"]), status=str(data.get("status", "finished")))
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise malformed(where, exc) from None
