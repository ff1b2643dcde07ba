"""Typed evaluation results of a run and their ``metrics.json`` form (schema: ``docs/metrics.md``).

A :class:`RunEvaluation` holds one :class:`MethodEvaluation` per method label (a detector,
or a detector + tracker pair), whose sections come from the metric families
(:mod:`omnibench.evaluation.family`). Every section is a dataclass of plain numbers, so
the JSON form is a direct mapping (NaN written as null and read back as NaN) and
:meth:`RunEvaluation.load` rebuilds the same objects from each family's ``Summary`` type.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
import typing
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
import pydantic

from omnibench import storage
from omnibench.errors import OmnibenchError
from omnibench.evaluation.claims import Claim
from omnibench.evaluation.families.cdnet_pixel import CdnetPixel, PixelSummary
from omnibench.evaluation.families.detection_rate import DetectionRate, DetectionRateSummary
from omnibench.evaluation.families.false_positives import FalsePositives, FalsePositiveSummary
from omnibench.evaluation.families.lighting import Lighting, LightingSummary
from omnibench.evaluation.families.localisation import Localisation, LocalisationSummary
from omnibench.evaluation.families.motion import MotionDetectionRate, MotionSummary
from omnibench.evaluation.families.timing import Timing, TimingSummary
from omnibench.evaluation.families.tracking import Tracking, TrackingSummary
from omnibench.evaluation.family import FALLBACK_REL, family_classes, to_plain
from omnibench.evaluation.settings import EvaluationSettings

#: Identifier and version of the ``metrics.json`` layout.
SCHEMA = "omnibench.metrics/1"
#: File name of a run's stored evaluation in its run directory.
METRICS_FILE = "metrics.json"
#: Columns of :func:`metric_table`.
METRIC_COLUMNS = ("method", "metric", "value", "ci_lo", "ci_hi", "direction", "abs", "rel", "withheld", "units")


@dataclass(frozen=True, slots=True)
class MethodEvaluation:
    """Everything measured for one method label over the clips of a run.

    The sections are those of the metric families (:mod:`omnibench.evaluation.family`),
    keyed by each family's ``section``; the built-in ones are typed properties
    (``m.false_positives``, ``m.tracking`` ...), any family's section is ``Family.of(m)``.
    A section is None where its family has nothing to report (no exhaustive clip, no label
    images, no tracker).

    Parameters
    ----------
    label : str
        Method label (``detector`` or ``detector+tracker``).
    detector, tracker : str, str or None
        Component labels.
    clips : list of str
        Clips evaluated.
    sections : dict
        Family section -> its combined value.
    notes : list of str
        Human-readable notes (skipped metrics and why).
    """

    label: str
    detector: str
    tracker: str | None
    clips: list[str]
    sections: dict[str, Any]
    notes: list[str] = field(default_factory=list)

    # The built-in families' sections, typed; a family of one's own reads its section with ``Family.of(method)``.
    @property
    def detection_rate(self) -> DetectionRateSummary:
        """Detection rate per class and distance bin (:mod:`omnibench.evaluation.families.detection_rate`)."""
        return DetectionRate.of(self) or {}

    @property
    def motion_detection_rate(self) -> MotionSummary:
        """Detection rate per motion state, class and bin, or None (:mod:`omnibench.evaluation.families.motion`)."""
        return MotionDetectionRate.of(self)

    @property
    def false_positives(self) -> FalsePositiveSummary | None:
        """False-positive counts and rate, or None without an exhaustive clip."""
        return FalsePositives.of(self)

    @property
    def tracking(self) -> TrackingSummary | None:
        """Tracking accuracy, or None for a detector alone."""
        return Tracking.of(self)

    @property
    def timing(self) -> TimingSummary:
        """Stage times per frame."""
        return Timing.of(self)

    @property
    def localisation(self) -> LocalisationSummary:
        """Box localisation of the matched detections."""
        return Localisation.of(self)

    @property
    def pixel(self) -> PixelSummary | None:
        """CDnet pixel metrics, or None without label images."""
        return CdnetPixel.of(self)

    @property
    def lighting(self) -> LightingSummary | None:
        """Detection and false-positive rates per lighting change, or None."""
        return Lighting.of(self)

    def to_json(self) -> dict[str, Any]:
        """The method's ``metrics.json`` mapping: label, components, clips, one key per section, notes."""
        head = {"label": self.label, "detector": self.detector, "tracker": self.tracker, "clips": list(self.clips)}
        return {**head, **{k: to_plain(v) for k, v in self.sections.items()}, "notes": list(self.notes)}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> MethodEvaluation:
        """Inverse of :meth:`to_json`; a section no registered family declares is kept as read."""
        head = ("label", "detector", "tracker", "clips", "notes")
        sections: dict[str, Any] = {}
        for fam in family_classes():
            if fam.section in data:
                sections[fam.section] = _from_plain(fam.Summary, data[fam.section])
        sections.update({k: v for k, v in data.items() if k not in head and k not in sections})
        return cls(label=str(data["label"]), detector=str(data["detector"]),
                   tracker=None if data["tracker"] is None else str(data["tracker"]),
                   clips=[str(c) for c in data["clips"]], sections=sections,
                   notes=[str(n) for n in data.get("notes", [])])


@dataclass(frozen=True, slots=True)
class RunEvaluation:
    """The evaluation of a run: method label -> :class:`MethodEvaluation`, with the settings used.

    Parameters
    ----------
    methods : dict
        Method label -> its evaluation over all clips of the run.
    settings : EvaluationSettings
        The evaluation settings used (``metrics.json`` holds their JSON form).
    schema : str
        Layout identifier of ``metrics.json``.
    claims : list of Claim
        [P]'s claims with the verdicts this run's numbers give (:mod:`omnibench.evaluation.claims`).
    by_clip : dict
        Clip id -> method label -> its evaluation on that clip alone, when the run has more than
        one clip (per-condition numbers of ``configs/stress.yaml``, seed-to-seed spread otherwise).
    """

    methods: dict[str, MethodEvaluation]
    settings: EvaluationSettings
    schema: str = SCHEMA
    claims: list[Claim] = field(default_factory=list)
    by_clip: dict[str, dict[str, MethodEvaluation]] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """The ``metrics.json`` mapping (NaN kept as float NaN; :meth:`save` writes them as null)."""
        return {"claims": [c.to_dict() for c in self.claims],
                "methods": {k: m.to_json() for k, m in self.methods.items()}, "settings": self.settings.model_dump(mode="json"),
                "by_clip": {clip: {k: m.to_json() for k, m in methods.items()} for clip, methods in self.by_clip.items()},
                "schema": self.schema}

    def save(self, path: str | Path) -> Path:
        """Write ``metrics.json`` atomically."""
        return storage.write_json(path, self.to_json())

    @classmethod
    def load(cls, path: str | Path) -> RunEvaluation:
        """Read a ``metrics.json`` written by :meth:`save`."""
        return cls.from_json(storage.read_json(path, "metrics file"), where=str(path))

    @classmethod
    def from_json(cls, data: dict[str, Any], where: str = "metrics.json") -> RunEvaluation:
        """Inverse of :meth:`to_json`."""
        if not isinstance(data, dict) or data.get("schema") != SCHEMA:
            found = data.get("schema") if isinstance(data, dict) else type(data).__name__
            raise OmnibenchError(where, f"not an omnibench metrics file (schema {found!r}, expected {SCHEMA!r})")
        try:
            return cls(methods={str(k): MethodEvaluation.from_json(v) for k, v in data["methods"].items()},
                       settings=EvaluationSettings.model_validate(data["settings"]), schema=SCHEMA,
                       claims=[Claim.from_dict(c) for c in data.get("claims", [])],
                       by_clip={str(clip): {str(k): MethodEvaluation.from_json(v) for k, v in methods.items()}
                                for clip, methods in data.get("by_clip", {}).items()})
        except pydantic.ValidationError as exc:
            first = exc.errors()[0]
            key = ".".join(str(k) for k in first["loc"])
            raise OmnibenchError(f"{where}: settings.{key}", str(first["msg"])) from None
        except (KeyError, TypeError, ValueError) as exc:
            raise OmnibenchError(where, f"malformed metrics file: {exc}") from None

    def to_frame(self) -> pd.DataFrame:
        """A long table ``method, section, cls, bin, metric, value`` of every number (each family gives its rows)."""
        families = [cls() for cls in family_classes()]
        rows = [(label, *row) for label, m in self.methods.items() for fam in families
                for row in fam.rows(m.sections.get(fam.section))]
        return pd.DataFrame.from_records(rows, columns=["method", "section", "cls", "bin", "metric", "value"])


def metric_table(ev: RunEvaluation) -> pd.DataFrame:
    """Every compared metric of a run: ``method, metric, value, ci_lo, ci_hi, direction, abs, rel, withheld, units``.

    The rows of ``omnibench compare`` and the regression gate; each family names its
    metrics and gives their direction and default tolerance. A metric a family withholds on
    the run's clips (:meth:`~omnibench.evaluation.family.MetricFamily.withheld`) is a row
    with NaN value and interval and its reason in ``withheld`` (empty for the others).
    ``units`` is the number of independent units behind a rate (:meth:`MetricFamily.units`; 0 when
    the family gives none).
    """
    fams = [cls() for cls in family_classes()]
    rows = []
    for label, method in ev.methods.items():
        for fam in fams:
            summary = method.sections.get(fam.section)
            units = fam.units(summary)
            for name, value, lo, hi in fam.values(summary):
                spec = fam.spec_for(name)
                rows.append((label, name, value, lo, hi, fam.direction(name, summary),
                             spec.abs if spec else 0.0, spec.rel if spec else FALLBACK_REL, "", units.get(name, 0)))
            for name, reason in fam.withheld(summary, method.tracker):
                spec = fam.spec_for(name)
                rows.append((label, name, math.nan, math.nan, math.nan, fam.direction(name, summary),
                             spec.abs if spec else 0.0, spec.rel if spec else FALLBACK_REL, reason, 0))
    frame = pd.DataFrame(rows, columns=list(METRIC_COLUMNS))
    # values before directions: a method whose sections are all empty still yields typed columns
    return frame.astype({"value": float, "ci_lo": float, "ci_hi": float, "units": int}) if not frame.empty else frame


@functools.cache
def _dataclass_fields(tp: type) -> tuple[tuple[str, Any, bool], ...]:
    """``(name, type, required)`` of every field of a dataclass, resolved once per class.

    Resolving the type hints is most of the cost of reading a ``metrics.json`` (every cell of
    every method and clip is a dataclass), so it is done once per class, not once per value.
    """
    hints = typing.get_type_hints(tp)
    return tuple((f.name, hints[f.name],
                  f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING)
                 for f in dataclasses.fields(tp))


def _from_plain(tp: Any, value: Any) -> Any:
    """Rebuild a value of type ``tp`` from its JSON form."""
    return _converter(tp)(value)


@functools.cache
def _converter(tp: Any) -> Callable[[Any], Any]:
    """The function that rebuilds a value of type ``tp`` from its JSON form, made once per type.

    Deciding what ``tp`` is (a union, a dataclass, a container, a scalar) was most of the cost of reading a
    large ``metrics.json`` when done again for every value; the rules are those of each branch below.
    """
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        missing = math.nan if float in args else None
        inner = _converter(args[0])
        return lambda value: missing if value is None else inner(value)
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        return _dataclass_converter(tp)
    if origin is dict:
        _, vt = typing.get_args(tp)
        item = _converter(vt)
        return lambda value: {k: item(v) for k, v in value.items()}
    if origin is list:
        (vt,) = typing.get_args(tp)
        element = _converter(vt)
        return lambda value: [element(v) for v in value]
    if tp is float:
        return lambda value: math.nan if value is None else float(value)
    if tp is int:
        return int
    if tp is Any:
        return lambda value: math.nan if value is None else value
    return lambda value: value


def _dataclass_converter(tp: type) -> Callable[[Any], Any]:
    """:func:`_converter` of a dataclass: its fields' converters are looked up on first use (a field may name
    its own class)."""
    fields: list[tuple[str, Callable[[Any], Any], bool]] = []

    def convert(value: Any) -> Any:
        if not fields:
            fields.extend((name, _converter(hint), required) for name, hint, required in _dataclass_fields(tp))
        return tp(**{name: conv(value[name]) for name, conv, required in fields if required or name in value})

    return convert
