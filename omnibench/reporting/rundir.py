"""Read-only access to a finished run directory, for reports, comparisons and overlays.

A run directory (written by :mod:`omnibench.runner`) holds ``manifest.json``,
``metrics.json`` (:class:`~omnibench.evaluation.results.RunEvaluation`), ``jobs.json``
(the detect and evaluate jobs and the clips) and ``jobs/<job_id>/`` with the record
tables (``detections``, ``timings``, ``tracks-<tracker>`` Parquet in detect jobs;
``matches-<k>`` Parquet in evaluate jobs, ``k = 0`` for the detector alone and
``k = 1, 2 ...`` for its trackers in ``jobs.json`` order). Nothing here recomputes a
result.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import pandas as pd

from omnibench.clips.model import Clip
from omnibench.errors import OmnibenchError
from omnibench.evaluation.results import RunEvaluation


@dataclass(frozen=True)
class EvalJobEntry:
    """One evaluate job of ``jobs.json``: a clip x detector and the trackers that ran on it."""

    job_id: str
    clip_id: str
    detector: str
    detector_name: str
    trackers: tuple[str, ...]
    detect_jobs: tuple[str, ...]


class RunDirectory:
    """A finished run directory, opened for reading.

    Parameters
    ----------
    path : str or Path
        The run directory.

    Raises
    ------
    OmnibenchError
        When ``manifest.json`` or ``metrics.json`` is missing or unreadable.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not (self.path / "manifest.json").is_file():
            raise OmnibenchError(str(self.path), "not a run directory (no manifest.json)")
        if not (self.path / "metrics.json").is_file():
            raise OmnibenchError(str(self.path), "the run has no metrics.json (not finished? resume it with "
                                                 "omnibench run --resume)")

    @cached_property
    def manifest(self) -> dict[str, Any]:
        """``manifest.json`` as a mapping (resolved config under ``config``)."""
        return _read_json(self.path / "manifest.json")

    @cached_property
    def evaluation(self) -> RunEvaluation:
        """The stored evaluation (``metrics.json``)."""
        return RunEvaluation.load(self.path / "metrics.json")

    @cached_property
    def jobs(self) -> dict[str, Any]:
        """``jobs.json`` (empty lists when the run directory has none)."""
        path = self.path / "jobs.json"
        data = _read_json(path) if path.is_file() else {}
        return {"detect": data.get("detect", []), "evaluate": data.get("evaluate", []), "clips": data.get("clips", []),
                "failures": data.get("failures", [])}

    @property
    def config(self) -> dict[str, Any]:
        """The resolved config the run was started with."""
        return dict(self.manifest.get("config", {}))

    @property
    def name(self) -> str:
        """The run's name (config name, else the directory name)."""
        return str(self.config.get("name") or self.path.name)

    def detector_components(self) -> dict[str, str]:
        """Detector label -> registered name, in config order."""
        return {d.get("label") or d["name"]: d["name"] for d in self.config.get("detectors", [])}

    def tracker_components(self) -> dict[str, str]:
        """Tracker label -> registered name, in config order."""
        return {t.get("label") or t["name"]: t["name"] for t in self.config.get("trackers", [])}

    def eval_jobs(self) -> list[EvalJobEntry]:
        """The evaluate jobs, in plan order."""
        return [EvalJobEntry(e["job_id"], e["clip_id"], e["detector"], e.get("detector_name", e["detector"]),
                             tuple(e.get("trackers", [])), tuple(e.get("detect_jobs", []))) for e in self.jobs["evaluate"]]

    def eval_job(self, clip_id: str, detector: str) -> EvalJobEntry:
        """The evaluate job of one clip x detector."""
        for entry in self.eval_jobs():
            if entry.clip_id == clip_id and entry.detector == detector:
                return entry
        known = sorted({(e.clip_id, e.detector) for e in self.eval_jobs()})
        raise OmnibenchError(str(self.path), f"no job for clip {clip_id!r} and detector {detector!r} "
                                             f"(jobs: {', '.join(f'{c} x {d}' for c, d in known) or 'none'})")

    def job_meta(self, job_id: str) -> dict[str, Any]:
        """``jobs/<job_id>/job.json``."""
        return _read_json(self.path / "jobs" / job_id / "job.json")

    def image_size(self, entry: EvalJobEntry) -> tuple[tuple[int, int], bool]:
        """Processing size ``(w, h)`` and periodicity of a job's tables."""
        meta = self.job_meta(entry.job_id)
        size = meta.get("image_size")
        if not size:
            raise OmnibenchError(str(self.path / "jobs" / entry.job_id / "job.json"), "no image_size recorded")
        return (int(size[0]), int(size[1])), bool(meta.get("periodic"))

    def detections(self, entry: EvalJobEntry) -> pd.DataFrame:
        """The detection table of a clip x detector (chunks concatenated)."""
        return self._detect_tables(entry, [])["detections"]

    def tracks(self, entry: EvalJobEntry, tracker: str) -> pd.DataFrame:
        """The track table of one tracker on a clip x detector (chunk-distinct track ids)."""
        if tracker not in entry.trackers:
            raise OmnibenchError(str(self.path), f"tracker {tracker!r} did not run on detector {entry.detector!r} "
                                                 f"(trackers: {', '.join(entry.trackers) or 'none'})")
        return self._detect_tables(entry, [tracker])["tracks"][tracker]

    def matches(self, entry: EvalJobEntry, tracker: str | None = None) -> pd.DataFrame:
        """The evaluation's per-frame match table of the detector alone or of one of its trackers."""
        k = 0 if tracker is None else 1 + entry.trackers.index(tracker)
        path = self.path / "jobs" / entry.job_id / f"matches-{k}.parquet"
        if not path.is_file():
            raise OmnibenchError(str(path), "match table not found")
        return pd.read_parquet(path)

    def clip_entry(self, clip_id: str) -> dict[str, Any]:
        """The ``jobs.json`` entry of a clip (kind, path, format)."""
        for c in self.jobs["clips"]:
            if c["clip_id"] == clip_id:
                return c
        known = ", ".join(c["clip_id"] for c in self.jobs["clips"]) or "none"
        raise OmnibenchError(str(self.path), f"no clip {clip_id!r} in this run (clips: {known})")

    def open_clip(self, clip_id: str, path: str | Path | None = None) -> Clip:
        """Open a clip of the run (frames and ground truth), or the clip at ``path`` under that id.

        Raises
        ------
        OmnibenchError
            When the clip's files are gone (a synthetic clip whose cache was cleared).
        """
        from omnibench.runner.plan import ClipRef
        from omnibench.runner.work import open_ref

        entry = self.clip_entry(clip_id)
        target = Path(path) if path is not None else Path(entry["path"])
        if not target.exists():
            raise OmnibenchError(str(target), f"the files of clip {clip_id!r} are gone (regenerate with omnibench run "
                                              f"--resume, or pass the clip's path)")
        kind = entry["kind"] if path is None else ("manifest" if target.suffix in (".yaml", ".yml") else "path")
        return open_ref(ClipRef(clip_id, "", "manifest" if kind == "manifest" else "path", str(target),
                                entry.get("format") if path is None else None))

    def _detect_tables(self, entry: EvalJobEntry, trackers: list[str]) -> dict[str, Any]:
        from omnibench.runner.work import load_detect_tables

        dirs = [self.path / "jobs" / j for j in entry.detect_jobs]
        missing = [d for d in dirs if not (d / "job.json").is_file()]
        if missing:
            raise OmnibenchError(str(missing[0]), "detect job output not found")
        return load_detect_tables(dirs, trackers)


def _read_json(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise OmnibenchError(str(path), "file not found") from None
    except json.JSONDecodeError as exc:
        raise OmnibenchError(f"{path}:{exc.lineno}", f"not valid JSON: {exc.msg}") from None
