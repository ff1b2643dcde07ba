"""``readings.json``: what a run made of each reasonable reading of [P] (``omnibench.paper.readings``).

The claims of [P] are re-decided under every declared reading (``docs/robustness.md``); this
record says, for each reading the run made, what it changed against the run's own config, where
its combined metrics are and whether it finished::

    readings.json                       this record (ReadingsRecord)
    readings/<id>/metrics.json          a re-scoring reading's combined metrics
    readings/<id>/                      a re-run reading: a run directory of its own (metrics.json inside)
    readings/<id>-calibration/          tuned_thresholds: the calibration run on the never-scored clip

The default reading and readings that change only the level deciding a claim point to the
run's own ``metrics.json``. Paths are relative to the run directory. Every value is typed
(frozen dataclasses); :meth:`ReadingsRecord.to_json` / :meth:`ReadingsRecord.from_json`
convert to and from the file, which is written atomically (:mod:`omnibench.storage`). The
runner writes it (``omnibench.runner.readings``); the record sits in this layer so that the
claims engine and everything above it can read it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from omnibench import storage
from omnibench.containment import plain_name, relative_inside
from omnibench.errors import OmnibenchError

#: File name of the record in a run directory.
READINGS_FILE = "readings.json"
#: Folder of the readings' outputs in a run directory.
READINGS_DIR = "readings"
#: Version of the record's layout.
READINGS_LAYOUT = 1

Status = Literal["done", "failed"]
Kind = Literal["rescore", "rerun"]


def reading_dir(run_dir: Path, reading_id: str) -> Path:
    """The folder of a reading's outputs in a run directory."""
    return Path(run_dir) / READINGS_DIR / reading_id


def _number(value: Any) -> float:
    return math.nan if value is None else float(value)


@dataclass(frozen=True, slots=True)
class Change:
    """One setting a reading changed against the run's config: its key path, the run's value and the reading's."""

    key: str
    before: Any
    after: Any

    def to_json(self) -> dict[str, Any]:
        """The JSON form."""
        return {"key": self.key, "before": self.before, "after": self.after}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Change:
        """Inverse of :meth:`to_json`."""
        return cls(str(data["key"]), data["before"], data["after"])


@dataclass(frozen=True, slots=True)
class Unchanged:
    """A config entry the reading could not change, and why (a detector without ``processing_width``, a real clip)."""

    key: str
    reason: str

    def to_json(self) -> dict[str, Any]:
        """The JSON form."""
        return {"key": self.key, "reason": self.reason}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Unchanged:
        """Inverse of :meth:`to_json`."""
        return cls(str(data["key"]), str(data["reason"]))


@dataclass(frozen=True, slots=True)
class Candidate:
    """One candidate value of a tuned parameter and the detection rate it gave on the calibration clip."""

    value: Any
    label: str
    rate: float

    def to_json(self) -> dict[str, Any]:
        """The JSON form (a NaN rate is written as null)."""
        return {"value": self.value, "label": self.label, "rate": self.rate}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Candidate:
        """Inverse of :meth:`to_json`."""
        return cls(data["value"], str(data["label"]), _number(data["rate"]))


@dataclass(frozen=True, slots=True)
class TunedMethod:
    """A comparison method's tuning: its parameters, their default, every candidate's rate and the chosen value."""

    label: str
    parameters: tuple[str, ...]
    default: Any
    candidates: tuple[Candidate, ...]
    chosen: Any

    def to_json(self) -> dict[str, Any]:
        """The JSON form."""
        return {"label": self.label, "parameters": list(self.parameters), "default": self.default,
                "candidates": [c.to_json() for c in self.candidates], "chosen": self.chosen}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> TunedMethod:
        """Inverse of :meth:`to_json`."""
        return cls(str(data["label"]), tuple(str(p) for p in data["parameters"]), data["default"],
                   tuple(Candidate.from_json(c) for c in data["candidates"]), data["chosen"])


@dataclass(frozen=True, slots=True)
class Calibration:
    """The calibration of ``tuned_thresholds``: the run, its clip, the target's rate and each method's tuning.

    ``rate`` names the detection rate compared (``omnibench.runner.tuning.RATE``).
    """

    run: str
    clip: str
    target: str
    target_rate: float
    rate: str
    methods: tuple[TunedMethod, ...]

    def to_json(self) -> dict[str, Any]:
        """The JSON form."""
        return {"run": self.run, "clip": self.clip, "target": self.target, "target_rate": self.target_rate,
                "rate": self.rate, "methods": [m.to_json() for m in self.methods]}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Calibration:
        """Inverse of :meth:`to_json`."""
        return cls(str(data["run"]), str(data["clip"]), str(data["target"]), _number(data["target_rate"]),
                   str(data["rate"]), tuple(TunedMethod.from_json(m) for m in data["methods"]))


@dataclass(frozen=True, slots=True)
class ReadingResult:
    """What the run made of one reading.

    Parameters
    ----------
    id : str
        The reading (:func:`omnibench.paper.readings.reading`).
    kind : {"rescore", "rerun"}
        Re-scored stored detections, or a run of its own.
    level : {"object", "frame"}
        The level that decides detection-rate claims under this reading.
    status : {"done", "failed"}
        Whether its metrics were written.
    reason : str
        Why it failed (empty when done).
    changes : tuple of Change
        The settings it changed against the run's config (``evaluation.matching``, ``clips[0].fps`` ...).
    unchanged : tuple of Unchanged
        Entries it left as they are, and why.
    metrics : str or None
        Its ``metrics.json``, relative to the run directory (None when it failed).
    run : str or None
        Its run directory, relative to the run directory (re-run readings).
    jobs : tuple of str
        Its evaluation job ids (re-scoring readings; the jobs are in the run's ``jobs/``).
    jobs_computed, jobs_reused : int
        Jobs it computed, and jobs it took from the cache or the run directory.
    calibration : Calibration or None
        The tuning of ``tuned_thresholds``.
    """

    id: str
    kind: Kind
    level: str
    status: Status
    reason: str = ""
    changes: tuple[Change, ...] = ()
    unchanged: tuple[Unchanged, ...] = ()
    metrics: str | None = None
    run: str | None = None
    jobs: tuple[str, ...] = ()
    jobs_computed: int = 0
    jobs_reused: int = 0
    calibration: Calibration | None = None

    def to_json(self) -> dict[str, Any]:
        """The JSON form."""
        return {"id": self.id, "kind": self.kind, "level": self.level, "status": self.status, "reason": self.reason,
                "changes": [c.to_json() for c in self.changes], "unchanged": [u.to_json() for u in self.unchanged],
                "metrics": self.metrics, "run": self.run, "jobs": list(self.jobs),
                "jobs_computed": self.jobs_computed, "jobs_reused": self.jobs_reused,
                "calibration": None if self.calibration is None else self.calibration.to_json()}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> ReadingResult:
        """Inverse of :meth:`to_json`."""
        status, kind = data["status"], data["kind"]
        if status not in ("done", "failed") or kind not in ("rescore", "rerun"):
            raise ValueError(f"reading {data.get('id')!r}: status {status!r}, kind {kind!r}")
        for key in ("metrics", "run"):  # paths inside the run directory, never out of it
            if data.get(key) is not None and not relative_inside(data[key]):
                raise ValueError(f"reading {data.get('id')!r}: {key} {data[key]!r} is not a path inside the run "
                                 "directory (refused)")
        for job in data.get("jobs", []):
            if not plain_name(job):
                raise ValueError(f"reading {data.get('id')!r}: job id {job!r} is not a plain folder name of jobs/ "
                                 "(refused)")
        cal = data.get("calibration")
        return cls(id=str(data["id"]), kind=kind, level=str(data["level"]), status=status,
                   reason=str(data.get("reason", "")),
                   changes=tuple(Change.from_json(c) for c in data.get("changes", [])),
                   unchanged=tuple(Unchanged.from_json(u) for u in data.get("unchanged", [])),
                   metrics=data.get("metrics"), run=data.get("run"), jobs=tuple(str(j) for j in data.get("jobs", [])),
                   jobs_computed=int(data.get("jobs_computed", 0)), jobs_reused=int(data.get("jobs_reused", 0)),
                   calibration=None if cal is None else Calibration.from_json(cal))


@dataclass(frozen=True, slots=True)
class ReadingsRecord:
    """``readings.json``: every reading the run made, in the order of ``omnibench.paper.readings.READINGS``."""

    readings: tuple[ReadingResult, ...] = field(default_factory=tuple)
    layout: int = READINGS_LAYOUT

    def get(self, reading_id: str) -> ReadingResult:
        """The result of one reading (``KeyError`` when the run did not make it)."""
        for r in self.readings:
            if r.id == reading_id:
                return r
        raise KeyError(f"the run made no reading {reading_id!r} (made: {', '.join(r.id for r in self.readings)})")

    def with_result(self, result: ReadingResult) -> ReadingsRecord:
        """The record with ``result`` in place of the reading of the same id, or appended."""
        if any(r.id == result.id for r in self.readings):
            return ReadingsRecord(tuple(result if r.id == result.id else r for r in self.readings), self.layout)
        return ReadingsRecord((*self.readings, result), self.layout)

    def to_json(self) -> dict[str, Any]:
        """The JSON form."""
        return {"layout": self.layout, "readings": [r.to_json() for r in self.readings]}

    @classmethod
    def from_json(cls, data: Any, where: str = READINGS_FILE) -> ReadingsRecord:
        """Inverse of :meth:`to_json`; a malformed record is one :class:`OmnibenchError` naming ``where``."""
        try:
            layout = int(data["layout"])
            if layout > READINGS_LAYOUT:
                raise OmnibenchError(where, f"readings layout {layout} is newer than this omnibench reads "
                                            f"({READINGS_LAYOUT})")
            return cls(tuple(ReadingResult.from_json(r) for r in data["readings"]), layout)
        except (KeyError, TypeError, ValueError) as exc:
            raise OmnibenchError(where, f"malformed readings record: {exc}") from None

    def save(self, run_dir: Path) -> Path:
        """Write ``readings.json`` into ``run_dir`` atomically."""
        return storage.write_json(Path(run_dir) / READINGS_FILE, self.to_json())

    @classmethod
    def load(cls, run_dir: Path) -> ReadingsRecord:
        """Read ``readings.json`` of ``run_dir``."""
        path = Path(run_dir) / READINGS_FILE
        return cls.from_json(storage.read_json(path, "readings record"), where=str(path))
