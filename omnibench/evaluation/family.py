"""The metric-family contract: one module declares everything about a family of metrics (``docs/metrics.md``).

A family is a class registered with ``@registry.metrics.register("name")`` in its own
module under :mod:`omnibench.evaluation.families` (modules there are found without an
import list). It declares, in one place:

* ``Params``: a pydantic model of its parameters; the ``evaluation`` section of a config
  is composed of every built-in family's model (:mod:`omnibench.evaluation.settings`);
* :meth:`MetricFamily.compute`: its counts for one job (a clip through one method),
  kept in :attr:`JobEvaluation.counts` under its ``section``;
* :meth:`MetricFamily.combine`: its section of ``metrics.json`` for one method label
  from the counts of all its jobs (sum counts, then rates; never average rates);
  ``Summary`` is the section's type, from which ``metrics.json`` is read back;
* ``metrics``: its flat metric names (``"<section>: <key>"`` patterns) with direction,
  default gate tolerance, display title and format, which ``omnibench compare`` and the
  regression gate read through :func:`metric_table`; :meth:`MetricFamily.withheld` names
  those it does not report on a run's clips, with the reason (the gate: not testable);
* ``report`` and :meth:`MetricFamily.table`: the report section and table it adds.

:func:`build` makes a run's families from its settings; the evaluation, ``metrics.json``,
the report tables, ``compare`` and the gate loop over them
(:func:`omnibench.evaluation.results.metric_table` gives the compared and gated rows).
"""

from __future__ import annotations

import dataclasses
import math
from abc import ABC, abstractmethod
from collections.abc import Collection, Sequence
from dataclasses import dataclass, field
from fnmatch import fnmatchcase
from typing import TYPE_CHECKING, Any, ClassVar, Generic, Literal, Protocol, TypeVar, cast

from pydantic import BaseModel

from omnibench import registry
from omnibench.errors import OmnibenchError
from omnibench.evaluation.params import Parameters

if TYPE_CHECKING:
    import pandas as pd

    from omnibench.clips.model import Clip
    from omnibench.evaluation.matching import MatchRule
    from omnibench.evaluation.paired import UnitCounts
    from omnibench.evaluation.pixel import PixelConfusion

Direction = Literal["higher", "lower"]
#: Type of a family's combined section (its ``Summary``).
S = TypeVar("S")
#: Tolerance of a metric that no family declares (5 % of the baseline).
FALLBACK_REL = 0.05


@dataclass(frozen=True)
class Metric:
    """A flat metric of a family: name pattern, which way is better, default gate tolerance, display.

    Parameters
    ----------
    name : str
        ``fnmatch`` pattern of the flat names (``"false_positives: fp_rate"``, ``"detection rate *"``).
    direction : {"higher", "lower"}
        Which way the metric improves.
    abs, rel : float
        Default gate tolerance: ``abs + rel * |baseline|`` in the metric's unit (``docs/gate.md``).
    title : str
        Display name.
    fmt : str
        Format specification of its values.
    """

    name: str
    direction: Direction = "higher"
    abs: float = 0.0
    rel: float = 0.0
    title: str = ""
    fmt: str = ".4g"


@dataclass(frozen=True)
class ReportTable:
    """The report section and table a family contributes (ids are HTML anchors)."""

    section_id: str
    section_title: str
    intro: str
    table_id: str
    table_title: str


@dataclass
class JobInput:
    """What a family sees of one job: the clip, the record tables and the match tables.

    Parameters
    ----------
    clip : Clip
        The clip (ground truth in ``info.ref_size`` coordinates).
    gt : DataFrame
        Ground truth of the scored frames at the processing size.
    gt_matches, det_matches : DataFrame
        Ground-truth and detection match tables (:func:`omnibench.evaluation.detection.match_detections`).
    detections, tracks, timings : DataFrame
        Record tables; ``tracks`` None without a tracker.
    pixel : PixelConfusion or None
        Summed pixel confusion of the scored frames, when label images exist.
    rule : MatchRule
        Matching rule.
    width : float or None
        Image width when x wraps (ERP).
    frames : tuple of int
        Half-open range of scored frames.
    image_size : tuple of int
        Processing size ``(width, height)``.
    tracker_label : str or None
        The tracker, for detector + tracker methods.
    notes : list of str
        Families append what they skipped and why.
    """

    clip: Clip
    gt: pd.DataFrame
    gt_matches: pd.DataFrame
    det_matches: pd.DataFrame
    detections: pd.DataFrame
    tracks: pd.DataFrame | None
    timings: pd.DataFrame
    pixel: PixelConfusion | None
    rule: MatchRule
    width: float | None
    frames: tuple[int, int]
    image_size: tuple[int, int]
    tracker_label: str | None = None
    notes: list[str] = field(default_factory=list)


class HasSections(Protocol):
    """What holds family sections: a method's evaluation (``MethodEvaluation``), keyed by each family's ``section``."""

    @property
    def sections(self) -> dict[str, Any]: ...


class MetricFamily(ABC, Generic[S]):
    """Base of the metric families (module docstring); subclasses set the class attributes.

    A family is generic in its ``Summary`` type (``class Tracking(MetricFamily[TrackingSummary | None])``), so
    :meth:`of` reads its section of a method's evaluation as that type.

    Parameters
    ----------
    **params
        Values of the fields of ``Params`` (validated; defaults for the rest).
    """

    #: Key of the family's section in ``metrics.json`` and in :attr:`JobEvaluation.counts`.
    section: ClassVar[str]
    #: Prefix of the flat metric names (defaults to ``section``).
    label: ClassVar[str] = ""
    #: Position among the families (``metrics.json`` sections and report order).
    order: ClassVar[int] = 100
    #: The family's parameters.
    Params: ClassVar[type[BaseModel]] = Parameters
    #: Type of the combined section (None allowed: the section is absent), for reading ``metrics.json``.
    Summary: ClassVar[Any] = Any
    #: Compared and gated metrics.
    metrics: ClassVar[tuple[Metric, ...]] = ()
    #: The report section and table, or None.
    report: ClassVar[ReportTable | None] = None

    def __init__(self, **params: Any) -> None:
        #: The validated parameters (a family narrows the type to its ``Params``: ``params: DetectionRateParams``).
        self.params: BaseModel = self.Params(**params)

    @classmethod
    def of(cls: type[MetricFamily[S]], method: HasSections) -> S:
        """This family's section of ``method`` (its ``Summary``; None when the method has no such section)."""
        return cast(S, method.sections.get(cls.section))

    @classmethod
    def prefix(cls) -> str:
        """Prefix of the family's flat metric names."""
        return cls.label or cls.section

    @abstractmethod
    def compute(self, job: JobInput) -> Any:
        """The family's counts of one job (picklable; ``None`` when it has nothing to count)."""

    @abstractmethod
    def combine(self, jobs: Sequence[Any]) -> Any:
        """The family's section for the jobs of one method label (their ``counts[self.section]``)."""

    def method_notes(self, summary: Any) -> list[str]:
        """Notes the section adds to its method (none by default)."""
        return []

    def values(self, summary: Any) -> list[tuple[str, float, float, float]]:
        """``(flat name, value, ci_lo, ci_hi)`` of the declared metrics in a section.

        By default every number of the section's plain form (nested keys joined by ``.``,
        named ``"<prefix>: <key>"``) that a :attr:`metrics` pattern matches, without interval.
        """
        if summary is None:
            return []
        out = []
        for key, value in numbers(to_plain(summary)):
            name = f"{self.prefix()}: {key}"
            if self.spec_for(name) is not None:
                out.append((name, value, math.nan, math.nan))
        return out

    def withheld(self, summary: Any, tracker: str | None) -> list[tuple[str, str]]:
        """``(flat name, reason)`` of the declared metrics the section withholds (none by default).

        A metric is *withheld* when the clips do not support it (e.g. a false-positive rate
        on clips whose annotation is not exhaustive), as opposed to lost: the gate reports
        it as not testable instead of missing (``docs/gate.md``). ``tracker`` is the method's
        tracker label (None for a detector alone).
        """
        return []

    def units(self, summary: Any) -> dict[str, int]:
        """Independent units behind each rate of a section (flat name -> objects or blocks of frames; none by default).

        The regression gate scales a rate's tolerance by the sampling error of this count
        (``docs/gate.md``, Tolerances); a metric without one keeps its fixed tolerance.
        """
        return {}

    def unit_counts(self, jobs: Sequence[Any], names: Collection[str]) -> dict[str, UnitCounts]:
        """The per-unit counts of the rates ``names`` over one method's jobs (none by default).

        ``omnibench compare`` pairs them with another run's to give the paired interval of a
        difference (:mod:`omnibench.evaluation.paired`); a metric without them has none.
        """
        return {}

    def rows(self, summary: Any) -> list[tuple[str, str, str, str, float]]:
        """``(section, cls, bin, metric, value)`` rows of :meth:`RunEvaluation.to_frame`: every number of the section."""
        if summary is None:
            return []
        return [(self.section, "", "", k, v) for k, v in numbers(to_plain(summary))]

    def table(self, methods: Sequence[Any]) -> pd.DataFrame:
        """The family's report table over a run's methods (``MethodEvaluation``; empty by default)."""
        import pandas as pd

        return pd.DataFrame()

    @classmethod
    def spec_for(cls, name: str) -> Metric | None:
        """The declared metric a flat name belongs to, or None."""
        return next((m for m in cls.metrics if fnmatchcase(name, m.name)), None)

    def direction(self, name: str, summary: Any) -> Direction:
        """Which way ``name`` improves (``summary`` decides where a unit does)."""
        spec = self.spec_for(name)
        return spec.direction if spec is not None else "higher"


def family_classes() -> list[type[MetricFamily[Any]]]:
    """The registered families in their declared order."""
    # the registry keeps its classes as ``type``; the metrics registry holds MetricFamily subclasses only
    classes = [cast("type[MetricFamily[Any]]", info.cls) for info in registry.metrics.infos()]
    return sorted(classes, key=lambda c: (c.order, c.section))


def build(settings: BaseModel, sections: Collection[str] | None = None) -> list[MetricFamily[Any]]:
    """Every registered family with its parameters taken from ``settings`` (defaults for fields it lacks).

    ``sections``, when given, keeps only the families of those sections (in their declared order); a name no family
    declares is an :class:`~omnibench.errors.OmnibenchError` naming the known ones.
    """
    given = settings.model_dump()
    classes = family_classes()
    if sections is not None:
        chosen = set(known_sections(sections))
        classes = [c for c in classes if c.section in chosen]
    return [cls(**{k: given[k] for k in cls.Params.model_fields if k in given}) for cls in classes]


def section_names() -> list[str]:
    """The sections of the registered families, in their declared order."""
    return [c.section for c in family_classes()]


def known_sections(asked: Collection[str], where: str = "metrics") -> list[str]:
    """``asked`` in the families' declared order; a name no family declares is an
    :class:`~omnibench.errors.OmnibenchError` at ``where`` naming the known ones."""
    known = section_names()
    unknown = [name for name in asked if name not in known]
    if unknown:
        raise OmnibenchError(where, f"no metric family {', '.join(map(repr, unknown))} (known: {', '.join(known)})")
    return [name for name in known if name in asked]


def metric_spec(name: str) -> Metric | None:
    """The declared metric of a flat metric name (its direction, tolerance, title and format), or None."""
    for cls in family_classes():
        spec = cls.spec_for(name)
        if spec is not None:
            return spec
    return None


def tolerance_of(name: str) -> tuple[float, float]:
    """Default gate tolerance ``(abs, rel)`` of a flat metric name (5 % when no family declares it)."""
    for cls in family_classes():
        spec = cls.spec_for(name)
        if spec is not None:
            return spec.abs, spec.rel
    return 0.0, FALLBACK_REL


def ratio(a: float, b: float) -> float:
    """``a / b`` as float, NaN when ``b`` is 0."""
    return float(a) / float(b) if b else float("nan")


def numbers(d: dict[str, Any], prefix: str = "") -> list[tuple[str, float]]:
    """The numbers of a nested mapping as ``(dotted key, float)`` (booleans and text left out)."""
    out = []
    for k, v in d.items():
        if isinstance(v, dict):
            out.extend(numbers(v, f"{prefix}{k}."))
        elif isinstance(v, bool):
            continue
        elif isinstance(v, int | float):
            out.append((prefix + k, float(v)))
    return out


#: Types :func:`to_plain` returns as they are, and the field names of the dataclasses it has met.
_PLAIN = frozenset({str, int, float, bool, type(None)})
_FIELD_NAMES: dict[type, tuple[str, ...]] = {}


def to_plain(obj: Any) -> Any:
    """Dataclasses, mappings and sequences as plain JSON-ready values."""
    kind = type(obj)
    if kind in _PLAIN:
        return obj
    names = _FIELD_NAMES.get(kind)
    if names is None and dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        names = _FIELD_NAMES[kind] = tuple(f.name for f in dataclasses.fields(obj))
    if names is not None:
        return {name: to_plain(getattr(obj, name)) for name in names}
    if isinstance(obj, dict):
        return {str(k): to_plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_plain(v) for v in obj]
    return obj
