"""The kinds of claim [P] makes, each a rule that decides a verdict from a run (``docs/robustness.md``).

A rule reads its quantities through :mod:`omnibench.paper.quantities` for the methods named by their
role (:class:`~omnibench.paper.roles.MethodRoles`) and decides with :mod:`omnibench.paper.verdicts`.
Every rule returns a :class:`Decision`; the engine (:mod:`omnibench.paper.engine`) adds the claim's
id, sentence and source.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal, Protocol

from omnibench.evaluation.claims import Measured, Verdict
from omnibench.evaluation.families.false_positives import fp_rate_absence
from omnibench.evaluation.results import MethodEvaluation
from omnibench.paper import quantities as q
from omnibench.paper.quantities import FpReading, RunView
from omnibench.paper.readings import Level
from omnibench.paper.roles import MethodRoles
from omnibench.paper.verdicts import at_least, at_most, combine, compare

RoleName = Literal["proposed", "con1", "con2", "con3", "frame_subtraction"]


@dataclass(frozen=True, slots=True)
class Facts:
    """What a decision needs beyond the metrics: the reading's choices and the machine's load.

    Parameters
    ----------
    level : {"object", "frame"}
        The level that decides detection-rate claims.
    fp_reading : {"paper", "one_to_one"}
        The false-positive rate that decides Table 1.
    load_average : float or None
        The machine's 1-minute load average while the detectors ran (None: not recorded).
    cpus : int or None
        The machine's CPU count.
    """

    level: Level = "object"
    fp_reading: FpReading = "paper"
    load_average: float | None = None
    cpus: int | None = None

    @property
    def under_load(self) -> bool:
        """More runnable processes than CPUs while the detectors ran."""
        return self.load_average is not None and self.cpus is not None and self.load_average > self.cpus


@dataclass(frozen=True, slots=True)
class Decision:
    """A verdict, its reason and the values behind it."""

    verdict: Verdict
    reason: str
    measured: list[Measured] = field(default_factory=list)


class Rule(Protocol):
    """What every kind of claim offers the engine."""

    def decide(self, view: RunView, roles: MethodRoles, facts: Facts) -> Decision:
        """The verdict of the claim on ``view``."""


def _role(roles: MethodRoles, name: RoleName) -> str:
    return str(getattr(roles, name))


def _absent(label: str) -> Decision:
    """The decision on a claim whose method ``label`` the run does not have."""
    return Decision("not_testable", f"{label} not in this run")


def _missing(view: RunView, labels: Sequence[str]) -> list[str]:
    return [label for label in labels if view.detector(label) is None]


@dataclass(frozen=True, slots=True)
class Population:
    """A detection-rate population: a motion state, a class and a distance bin (``docs/metrics.md``)."""

    state: str
    cls: str = "all"
    bin: str = "all"

    def describe(self) -> str:
        """``moving within 30 m, all classes`` and the like."""
        cls = "all classes" if self.cls == "all" else self.cls
        where = "" if self.bin == "all" else f" {self.bin} m"
        return f"{self.state}{where}, {cls}"


def _quantity(method: MethodEvaluation, quantity: Population | None, facts: Facts
              ) -> tuple[Measured | None, Measured | None]:
    """A method's value of ``quantity`` (None: the FP rate) and its detail at the other level."""
    if quantity is None:
        return q.fp_rate(method, facts.fp_reading), None
    return q.detection(method, quantity.state, quantity.cls, quantity.bin, facts.level, method.label)


@dataclass(frozen=True, slots=True)
class Ordering:
    """Methods ordered on one quantity: each of ``chain``'s steps (``pairs="chain"``) or the first against
    each of the others (``pairs="first"``), ``claimed`` below (FP) or above (detection).

    ``quantity`` None is the false-positive rate of [P] Table 1; a :class:`Population` is a detection rate.
    ``detail_bins`` adds the per-bin rates of the same motion state as supporting detail.
    """

    methods: tuple[RoleName, ...]
    claimed: Literal["below", "above"]
    pairs: Literal["chain", "first"]
    quantity: Population | None = None
    detail_bins: bool = False

    def decide(self, view: RunView, roles: MethodRoles, facts: Facts) -> Decision:
        labels = [_role(roles, m) for m in self.methods]
        missing = _missing(view, labels)
        if missing:
            return Decision("not_testable", f"{', '.join(missing)} not in this run")
        values: list[Measured] = []
        details: list[Measured] = []
        for label in labels:
            method = view.detector(label)
            assert method is not None
            value, detail = _quantity(method, self.quantity, facts)
            if value is None:
                what = f"false-positive rate ({fp_rate_absence(method.false_positives) or 'not reported'})" \
                    if self.quantity is None else \
                    f"detection rate of {self.quantity.describe()} (no such object)"
                return Decision("not_testable", f"{label} has no {what}")
            values.append(value)
            details.extend([detail] if detail is not None else [])
        if self.pairs == "chain":
            pairs = list(zip(values, values[1:], strict=False))
        else:
            pairs = [(values[0], other) for other in values[1:]]
        steps = [compare(a, b, self.claimed) for a, b in pairs]
        scope = "" if self.quantity is None else self.quantity.describe()
        verdict, reason = combine(steps, shown=scope, reversed_=scope, unresolved=scope)
        if self.detail_bins and self.quantity is not None:
            details.extend(self._bins(view, labels, facts))
        return Decision(verdict, reason, values + details)

    def _bins(self, view: RunView, labels: Sequence[str], facts: Facts) -> list[Measured]:
        """Every method's rate in each finite bin of the population's state (supporting detail)."""
        assert self.quantity is not None
        first = view.detector(labels[0])
        out: list[Measured] = []
        for bin_name in q.distance_bins(first, "moving") if first is not None else []:
            for label in labels:
                method = view.detector(label)
                value, _ = q.detection(method, "moving", self.quantity.cls, bin_name, facts.level,
                                       f"{label} {bin_name} m") if method is not None else (None, None)
                if value is not None:
                    out.append(Measured(value.what, value.value, value.low, value.high, value.unit, value.n,
                                        role="detail"))
        return out


@dataclass(frozen=True, slots=True)
class Reaches:
    """A detection rate that reaches ``threshold`` for every reported class (``classes="each"``) or one class.

    ``population`` gives the motion state and bin; its ``cls`` is ignored when ``classes="each"``.
    """

    method: RoleName
    population: Population
    threshold: float
    threshold_note: str
    classes: Literal["each", "one"] = "each"

    def decide(self, view: RunView, roles: MethodRoles, facts: Facts) -> Decision:
        label = _role(roles, self.method)
        method = view.detector(label)
        if method is None:
            return _absent(label)
        names = q.classes(method) if self.classes == "each" else [self.population.cls]
        steps, measured = [], []
        for cls in names:
            what = f"{label} {cls} {self.population.state}" + ("" if self.population.bin == "all"
                                                               else f" {self.population.bin} m")
            value, detail = q.detection(method, self.population.state, cls, self.population.bin, facts.level, what)
            if value is None:
                continue
            steps.append(at_least(value, self.threshold))
            measured.extend([value] + ([detail] if detail is not None else []))
        if not steps:
            return Decision("not_testable", f"no {self.population.describe()} object in this run")
        verdict, reason = combine(steps, shown=self.threshold_note, reversed_=self.threshold_note,
                                  unresolved=self.threshold_note)
        return Decision(verdict, reason, measured)


@dataclass(frozen=True, slots=True)
class Tolerance:
    """A tracking figure [P] states without an interval, reproduced within ``factor`` times the paper's value."""

    figure: Literal["innovation", "matching_error"]
    paper_value: float
    factor: float

    def decide(self, view: RunView, roles: MethodRoles, facts: Facts) -> Decision:
        method = view.tracked(roles.proposed, roles.tracker)
        if method is None:
            return Decision("not_testable", f"{roles.proposed}+{roles.tracker} not in this run")
        value = q.tracker_figure(view, method, self.figure)
        if value is None:
            needs = "tracks" if self.figure == "innovation" else "tracks and ground-truth ids"
            return Decision("not_testable", f"{method.label} has no {needs} in this run")
        limit = self.paper_value * self.factor
        step = at_most(value, limit)
        over = (f"interval over {value.n} clips" if value.has_interval
                else f"{value.n} clip{'' if value.n == 1 else 's'}, an interval needs {q.MIN_CLIPS}")
        note = f"[P]: {q_format(self.paper_value, value.unit)}; tolerance {self.factor:g}x, RECON; {over}"
        verdict, reason = combine([step], shown=note, reversed_=note, unresolved=note)
        return Decision(verdict, reason, [value])


def q_format(value: float, unit: str) -> str:
    """A figure of [P] in its unit."""
    return f"{100 * value:.1f} %" if unit == "%" else f"{value:g} {unit}"


@dataclass(frozen=True, slots=True)
class RealTime:
    """The proposed detector's median time per frame against [P]'s budget (``budget_ms``) and figure (``paper_ms``).

    Timing carries no interval: ``holds`` below the budget; at or above it ``does_not_hold``, or
    ``inconclusive`` when the detectors ran on a machine under load (load average above its CPUs).
    """

    budget_ms: float
    paper_ms: float

    def decide(self, view: RunView, roles: MethodRoles, facts: Facts) -> Decision:
        method = view.detector(roles.proposed)
        if method is None:
            return _absent(roles.proposed)
        timed = q.median_frame_ms(method)
        if timed is None:
            return Decision("not_testable", f"{method.label} has no timing")
        median, frames = timed
        measured = [Measured(f"{method.label} median time per frame (detector alone)", median, unit="ms", n=frames),
                    Measured("[P] time per frame", self.paper_ms, unit="ms", role="detail"),
                    Measured("budget at 25 fps", self.budget_ms, unit="ms", role="detail")]
        if facts.load_average is not None:
            measured.append(Measured("load average while detecting", facts.load_average,
                                     unit=f"on {facts.cpus} CPUs", role="detail"))
        load = ("load average not recorded" if facts.load_average is None
                else f"load average {facts.load_average:.1f} on {facts.cpus} CPUs")
        paper = f"[P]: {self.paper_ms:g} ms on a 3.4 GHz i7 at 640x480; {load}"
        if median < self.budget_ms:
            return Decision("holds", f"median {median:.1f} ms < the {self.budget_ms:g} ms budget of 25 fps ({paper})",
                            measured)
        if facts.under_load:
            return Decision("inconclusive", f"median {median:.1f} ms >= the {self.budget_ms:g} ms budget of 25 fps, "
                            f"but measured on a machine under load ({paper})", measured)
        return Decision("does_not_hold", f"median {median:.1f} ms >= the {self.budget_ms:g} ms budget of 25 fps "
                        f"({paper})", measured)


@dataclass(frozen=True, slots=True)
class NoRiseInLight:
    """The proposed method's FP rate during lighting events at most ``margin`` above its steady-light rate."""

    margin: float

    def decide(self, view: RunView, roles: MethodRoles, facts: Facts) -> Decision:
        method = view.detector(roles.proposed)
        if method is None:
            return _absent(roles.proposed)
        cells = q.lighting_cells(method)
        if cells is None or not cells[1].frames:
            return Decision("not_testable", "no frame of this run is inside a lighting event "
                            "(configs/stress.yaml runs sunny_clouds)")
        steady, event = cells
        a = Measured(f"{method.label} FP rate, steady light", steady.fp_rate, steady.fp_rate_low, steady.fp_rate_high,
                     "%", n=steady.frames)
        b = Measured(f"{method.label} FP rate, lighting events", event.fp_rate, event.fp_rate_low, event.fp_rate_high,
                     "%", n=event.frames)
        if not (a.has_interval and b.has_interval) or not (math.isfinite(a.value) and math.isfinite(b.value)):
            return Decision("inconclusive", "no interval for the steady or the event FP rate", [a, b])
        rise = compare(b, a, "above")
        note = f"RECON margin {100 * self.margin:.0f} points"
        if rise.outcome == "shown":
            return Decision("does_not_hold", f"{rise.text.replace('claimed order', 'order of a rise')} ({note})",
                            [a, b])
        if b.high <= a.high + self.margin:
            return Decision("holds", f"{b.text()} stays within {100 * self.margin:.0f} points of {a.text()} ({note})",
                            [a, b])
        return Decision("inconclusive", f"{b.text()} is too wide to bound the rise over {a.text()} ({note})", [a, b])

