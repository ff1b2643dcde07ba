"""Typed evaluation results of a run and their ``metrics.json`` form (schema: ``docs/metrics.md``).

A :class:`RunEvaluation` holds one :class:`MethodEvaluation` per method label (a detector,
or a detector + tracker pair). Every value is a dataclass of plain numbers, so the JSON
form is a direct mapping (NaN written as null and read back as NaN) and
:meth:`RunEvaluation.load` rebuilds the same objects.
"""

from __future__ import annotations

import dataclasses
import json
import math
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from omnibench import storage
from omnibench.errors import OmnibenchError
from omnibench.evaluation.detection_rate import DetectionRateCell, RateCI
from omnibench.evaluation.pixel import CdnetMetrics, PixelConfusion
from omnibench.evaluation.timing import StageTiming

#: Identifier and version of the ``metrics.json`` layout.
SCHEMA = "omnibench.metrics/1"


@dataclass(frozen=True, slots=True)
class FalsePositiveSummary:
    """False positives of the exhaustively annotated clips ([P] Table 1, RECON ``FP / (TP + FP)``).

    A detection is a true positive when it lies on an annotated object (matched one-to-one,
    or a *duplicate*: a fragment or second detection of an object already matched) and a
    false positive when it lies on none (RECON, register item 13; see
    :mod:`omnibench.evaluation.detection`).

    Parameters
    ----------
    tp, fp, ignored : int
        One-to-one matched, false-positive and removed (ignored-object) detections.
    frames : int
        Scored frames.
    minutes : float
        Scored duration.
    fp_rate : float
        ``FP / (TP + duplicates + FP)``: detections on no object over all detections (NaN when skipped).
    fp_per_frame, fp_per_minute : float
        ``FP / frames`` and ``FP / minutes``.
    skipped_clips : list of str
        Clips left out because their annotation is not exhaustive.
    note : str
        Why something was skipped (empty when nothing was).
    fp_rate_low, fp_rate_high : float
        Percentile bootstrap interval of ``fp_rate`` resampling scored frames (the
        detections of one frame are correlated), at the settings' ``confidence``;
        NaN without resamples or detections, and in files written before it existed.
    duplicates : int
        Detections on an object that another detection already matched.
    fp_rate_one_to_one : float
        The strict rate ``(FP + duplicates) / (TP + duplicates + FP)`` of one-to-one matching.
    """

    tp: int
    fp: int
    ignored: int
    frames: int
    minutes: float
    fp_rate: float
    fp_per_frame: float
    fp_per_minute: float
    skipped_clips: list[str] = field(default_factory=list)
    note: str = ""
    fp_rate_low: float = math.nan
    fp_rate_high: float = math.nan
    duplicates: int = 0
    fp_rate_one_to_one: float = math.nan


@dataclass(frozen=True, slots=True)
class LocalisationSummary:
    """Recall and localisation of matched detections (all reported classes, all distances).

    Parameters
    ----------
    instances, matches : int
        Ground-truth instances and those matched one-to-one (no group rule).
    recall : float
        ``matches / instances``.
    mean_centre_error_px : float
        Mean seam-aware distance from the detection centre to the ground-truth box centre.
    mean_iou : float
        Mean IoU of the matched pairs.
    """

    instances: int
    matches: int
    recall: float
    mean_centre_error_px: float
    mean_iou: float


@dataclass(frozen=True, slots=True)
class PixelSummary:
    """CDnet pixel metrics: summed confusion, metrics per clip and their CDnet average."""

    confusion: PixelConfusion
    per_clip: dict[str, CdnetMetrics]
    mean: CdnetMetrics


@dataclass(frozen=True, slots=True)
class TrackingSummary:
    """Tracking metrics (spec §7.1, §7.3).

    Parameters
    ----------
    innovation_px : float
        [P]'s mean ``|p_pred - p_det|`` over associations (px).
    innovation_pairs : int
        Associations with a prediction.
    matching_error_rate : float
        Wrong associations over associations with a matched detection (RECON).
    wrong_associations, associations : int
        Its numerator and denominator.
    position_error_px, position_error_m : float
        Mean ``|p_est - GT centre|`` over matched pairs, pixels and metres (NaN without geometry).
    position_pairs, position_pairs_m : int
        Pairs behind each mean.
    clear : dict
        MOTA, MOTP (with ``motp_unit``), IDF1, IDP, IDR and the CLEAR/identity counts.
    hota : dict
        HOTA, DetA, AssA, DetRe, DetPr, AssRe, AssPr, LocA.
    skipped_clips : list of str
        Clips without ground-truth identities (no tracking metrics).
    note : str
        Why clips were skipped.
    """

    innovation_px: float
    innovation_pairs: int
    matching_error_rate: float
    wrong_associations: int
    associations: int
    position_error_px: float
    position_error_m: float
    position_pairs: int
    position_pairs_m: int
    clear: dict[str, Any]
    hota: dict[str, float]
    skipped_clips: list[str] = field(default_factory=list)
    note: str = ""


@dataclass(frozen=True, slots=True)
class TimingSummary:
    """Per-stage ms/frame with the CPU and the processing size."""

    stages: dict[str, StageTiming]
    image_sizes: list[list[int]]
    cpu: str
    warmup_frames: int


@dataclass(frozen=True, slots=True)
class MethodEvaluation:
    """Everything measured for one method label over the clips of a run.

    Parameters
    ----------
    label : str
        Method label (``detector`` or ``detector+tracker``).
    detector, tracker : str, str or None
        Component labels.
    clips : list of str
        Clips evaluated.
    detection_rate : dict
        ``class -> bin -> DetectionRateCell``.
    false_positives : FalsePositiveSummary or None
        None when no clip is exhaustively annotated (see ``notes``).
    localisation : LocalisationSummary
        Recall and localisation.
    pixel : PixelSummary or None
        CDnet metrics when label images exist.
    tracking : TrackingSummary or None
        Tracking metrics for detector + tracker labels.
    timing : TimingSummary
        Stage times.
    notes : list of str
        Human-readable notes (skipped metrics and why).
    """

    label: str
    detector: str
    tracker: str | None
    clips: list[str]
    detection_rate: dict[str, dict[str, DetectionRateCell]]
    false_positives: FalsePositiveSummary | None
    localisation: LocalisationSummary
    pixel: PixelSummary | None
    tracking: TrackingSummary | None
    timing: TimingSummary
    notes: list[str] = field(default_factory=list)


@dataclass(frozen=True, slots=True)
class RunEvaluation:
    """The evaluation of a run: method label -> :class:`MethodEvaluation`, with the settings used."""

    methods: dict[str, MethodEvaluation]
    settings: dict[str, Any]
    schema: str = SCHEMA

    def to_json(self) -> dict[str, Any]:
        """The ``metrics.json`` mapping (NaN kept as float NaN; :meth:`save` writes them as null)."""
        return _to_plain(self)

    def save(self, path: str | Path) -> Path:
        """Write ``metrics.json`` atomically."""
        return storage.write_json(path, self.to_json())

    @classmethod
    def load(cls, path: str | Path) -> RunEvaluation:
        """Read a ``metrics.json`` written by :meth:`save`."""
        path = Path(path)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise OmnibenchError(str(path), "metrics file not found") from None
        except json.JSONDecodeError as exc:
            raise OmnibenchError(f"{path}:{exc.lineno}", f"not valid JSON: {exc.msg}") from None
        return cls.from_json(data, where=str(path))

    @classmethod
    def from_json(cls, data: dict[str, Any], where: str = "metrics.json") -> RunEvaluation:
        """Inverse of :meth:`to_json`."""
        if not isinstance(data, dict) or data.get("schema") != SCHEMA:
            found = data.get("schema") if isinstance(data, dict) else type(data).__name__
            raise OmnibenchError(where, f"not an omnibench metrics file (schema {found!r}, expected {SCHEMA!r})")
        try:
            return _from_plain(cls, data)
        except (KeyError, TypeError, ValueError) as exc:
            raise OmnibenchError(where, f"malformed metrics file: {exc}") from None

    def to_frame(self) -> pd.DataFrame:
        """A long table ``method, section, cls, bin, metric, value`` of every number."""
        rows: list[tuple] = []
        for label, m in self.methods.items():
            for cls, bins in m.detection_rate.items():
                for b, cell in bins.items():
                    for level in ("frame", "object"):
                        rc: RateCI = getattr(cell, level)
                        for k in ("rate", "low", "high", "hits", "total"):
                            rows.append((label, f"detection_rate.{level}", cls, b, k, float(getattr(rc, k))))
            sections = {"false_positives": m.false_positives, "localisation": m.localisation}
            for name, obj in sections.items():
                if obj is not None:
                    rows.extend((label, name, "", "", k, v) for k, v in _numbers(_to_plain(obj)))
            if m.pixel is not None:
                rows.extend((label, "pixel", "", "", k, v) for k, v in _numbers(_to_plain(m.pixel.mean)))
            if m.tracking is not None:
                rows.extend((label, "tracking", "", "", k, v) for k, v in _numbers(_to_plain(m.tracking)))
            for stage, st in m.timing.stages.items():
                rows.extend((label, "timing", "", stage, k, v) for k, v in _numbers(_to_plain(st)))
        return pd.DataFrame.from_records(rows, columns=["method", "section", "cls", "bin", "metric", "value"])


def _numbers(d: dict[str, Any], prefix: str = "") -> list[tuple[str, float]]:
    out = []
    for k, v in d.items():
        if isinstance(v, dict):
            out.extend(_numbers(v, f"{prefix}{k}."))
        elif isinstance(v, bool):
            continue
        elif isinstance(v, int | float):
            out.append((prefix + k, float(v)))
    return out


def _to_plain(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: _to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(k): _to_plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_to_plain(v) for v in obj]
    return obj


def _from_plain(tp: Any, value: Any) -> Any:
    """Rebuild a value of type ``tp`` from its JSON form."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            return math.nan if float in args else None
        return _from_plain(args[0], value)
    if dataclasses.is_dataclass(tp):
        hints = typing.get_type_hints(tp)
        kwargs = {f.name: _from_plain(hints[f.name], value[f.name])
                  for f in dataclasses.fields(tp) if f.name in value or f.default is dataclasses.MISSING}
        return tp(**kwargs)
    if origin is dict:
        _, vt = typing.get_args(tp)
        return {k: _from_plain(vt, v) for k, v in value.items()}
    if origin is list:
        (vt,) = typing.get_args(tp)
        return [_from_plain(vt, v) for v in value]
    if tp is float:
        return math.nan if value is None else float(value)
    if tp is int:
        return int(value)
    if tp is Any:
        return math.nan if value is None else value
    return value
