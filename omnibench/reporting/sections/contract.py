"""The contract of a report section: what a hook sees (:class:`SectionContext`) and where it is registered.

A hook is a function ``SectionContext -> Section | None`` registered with :func:`section_of`
under a key: the metric family whose numbers it shows (a class of
:mod:`omnibench.evaluation.families`), or a :class:`RunSection` for the sections that belong
to the run as a whole. :func:`ordered` gives the registered entries in report order (with the
generic family tables that :mod:`omnibench.reporting.sections.family_tables` adds).
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TypeAlias

from omnibench.evaluation.family import MetricFamily
from omnibench.evaluation.results import RunEvaluation
from omnibench.reporting.content import Section
from omnibench.reporting.reference import PaperReference
from omnibench.reporting.style import MethodStyles
from omnibench.rundir import RunDirectory

#: Position of the generic tables of the metric families (``MetricFamily.report``), in family order among themselves.
FAMILY_TABLES_ORDER = 60.0


class RunSection(enum.Enum):
    """The report sections of a run that belong to no metric family."""

    #: A sweep run's fronts and its rates at [P] Table 1's FP rates (``docs/sweeps.md``).
    OPERATING_CURVES = "operating curves"
    #: Each clip on its own (one condition per clip of ``configs/stress.yaml``).
    PER_CLIP = "per clip"
    #: Detections, tracks and ground truth drawn on frames ([P] Fig. 14).
    OVERLAY = "overlay"
    #: Every detector's missed objects and false detections as crops (``docs/gallery.md``).
    FAILURE_CASES = "failure cases"
    #: [S2]'s classifier and track-success tables and claims (``docs/s2.md``).
    S2 = "s2"


#: What a hook is registered under: the family class whose numbers it shows, or a run-level section.
SectionKey: TypeAlias = type[MetricFamily] | RunSection


@dataclass(frozen=True)
class SectionContext:
    """What every section hook reads: the opened run and what the report decided about its methods.

    Parameters
    ----------
    run : RunDirectory
        The opened run (stored results, job tables, clips).
    evaluation : RunEvaluation
        Its ``metrics.json``.
    styles : MethodStyles
        Colour, marker and order of every method.
    paper : PaperReference
        [P]'s reported values (reference columns and lines).
    primary : str
        The detector label the single-method figures show (``assemble.primary_detector``).
    components : mapping of str to str
        Detector label -> registered detector name.
    notes : list of str
        The report's notes; a hook appends what it could not show and why.
    with_strip : bool
        Draw the overlay strip (it needs the clip's frames).
    step : callable
        Called with a few words as each longer sub-step of the hook starts (a figure, the tables it
        reads), shown after the section's own progress line (``report [2.1 s]: section 1/13: ...: figure 2/3``);
        does nothing by default.
    """

    run: RunDirectory
    evaluation: RunEvaluation
    styles: MethodStyles
    paper: PaperReference
    primary: str
    components: Mapping[str, str]
    notes: list[str]
    with_strip: bool = True
    step: Callable[[str], None] = field(default=lambda what: None, compare=False)


#: A report section hook: the section, or None when the run has no such section (it is then left out).
SectionHook: TypeAlias = Callable[[SectionContext], Section | None]


@dataclass(frozen=True)
class SectionEntry:
    """A registered hook with its key and position.

    Parameters
    ----------
    key : type of MetricFamily or RunSection
        The family whose numbers the hook shows, or the run-level section it is.
    order : float
        Position in the report (lower first; ties keep the registration order).
    hook : callable
        ``SectionContext -> Section | None``.
    draws_table : bool
        The hook shows its family's declared table (``MetricFamily.report``) itself, so the
        generic table of that family is left out.
    """

    key: SectionKey
    order: float
    hook: SectionHook
    draws_table: bool = False


_ENTRIES: list[SectionEntry] = []


def section_of(key: SectionKey, *, order: float, draws_table: bool = False) -> Callable[[SectionHook], SectionHook]:
    """Register the decorated function as a report section hook of ``key`` at ``order``.

    Parameters
    ----------
    key : type of MetricFamily or RunSection
        The family class (``DetectionRate``) or the run-level section (``RunSection.PER_CLIP``).
    order : float
        Position in the report; the built-in hooks use 10 to 80 (``docs/internals.md``, Reporting).
    draws_table : bool
        True when the hook replaces its family's generic table.

    Raises
    ------
    TypeError
        ``key`` is neither a metric family class nor a :class:`RunSection`.
    """
    if not isinstance(key, RunSection) and not (isinstance(key, type) and issubclass(key, MetricFamily)):
        raise TypeError(f"a section key is a MetricFamily class or a RunSection, not {key!r}")

    def register(hook: SectionHook) -> SectionHook:
        _ENTRIES.append(SectionEntry(key, float(order), hook, draws_table))
        return hook

    return register


def remove_section(hook: SectionHook) -> None:
    """Unregister every entry of ``hook`` (a test's throw-away hook)."""
    _ENTRIES[:] = [e for e in _ENTRIES if e.hook is not hook]


def registered() -> tuple[SectionEntry, ...]:
    """The registered entries in registration order."""
    return tuple(_ENTRIES)


def ordered(extra: Sequence[SectionEntry] = ()) -> list[SectionEntry]:
    """The registered entries and ``extra`` (after them on a tie) sorted by ``order``."""
    return sorted([*_ENTRIES, *extra], key=lambda e: e.order)


def draws_own_table(family: type[MetricFamily]) -> bool:
    """True when a registered hook of ``family`` shows the family's declared table itself."""
    return any(e.key is family and e.draws_table for e in _ENTRIES)
