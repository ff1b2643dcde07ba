"""The rules that turn measured values and their intervals into one of four verdicts (``docs/robustness.md``).

Every rule compares intervals, never bare values, and tells apart evidence *for* a claim, evidence
*against* it and no evidence:

* a **comparison** ("A has fewer false positives than B"): ``shown`` when the intervals separate in
  the claimed order, ``reversed`` when they separate in the other order, ``unresolved`` when they
  overlap or one has no interval;
* a **level** ("a very high detection rate"): ``shown`` when the lower bound reaches the threshold,
  ``reversed`` when the upper bound stays below it, ``unresolved`` in between or without an interval;
* a **tolerance** on a figure [P] states without an interval: ``shown`` when the upper bound is within
  the tolerance, ``reversed`` when the lower bound is beyond it, ``unresolved`` in between.

A claim made of several such steps :func:`combine` s them: ``does_not_hold`` as soon as one step is
reversed, ``holds`` when every step is shown, ``inconclusive`` otherwise. Each step's text says what
was measured, in the order measured ("con2 43.7 % > con1 29.8 %: the intervals separate in the reverse
order"), so a reason can be acted on without opening the tables.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from omnibench.evaluation.claims import Measured, Verdict, format_value

Outcome = Literal["shown", "reversed", "unresolved"]


@dataclass(frozen=True, slots=True)
class Step:
    """One comparison inside a claim, with its outcome and a sentence saying what was measured."""

    outcome: Outcome
    text: str


def _no_interval(m: Measured) -> str:
    units = "" if m.n is None else f" (n = {m.n})"
    return f"{m.what} {m.value_text()} has no interval{units}"


def compare(a: Measured, b: Measured, claimed: Literal["below", "above"]) -> Step:
    """Is ``a`` below (or above) ``b``, with separated intervals?

    Parameters
    ----------
    a, b : Measured
        The two values (same unit).
    claimed : {"below", "above"}
        The claimed relation of ``a`` to ``b``.
    """
    for m in (a, b):
        if not m.has_interval:
            return Step("unresolved", _no_interval(m))
    sign = "<" if a.value < b.value else (">" if a.value > b.value else "=")
    values = f"{a.what} {a.value_text()} {sign} {b.what} {b.value_text()}"
    below, above = a.high < b.low, a.low > b.high
    if (claimed == "below" and below) or (claimed == "above" and above):
        return Step("shown", f"{values}: the intervals separate in the claimed order")
    if (claimed == "below" and above) or (claimed == "above" and below):
        return Step("reversed", f"{values}: the intervals separate in the reverse order")
    return Step("unresolved", f"{values}: the intervals overlap ({_bounds(a)} and {_bounds(b)})")


def _bounds(m: Measured) -> str:
    return f"[{format_value(m.low, m.unit)}, {format_value(m.high, m.unit)}]"


def at_least(m: Measured, threshold: float) -> Step:
    """Does ``m`` reach ``threshold`` (lower bound at or above it)?"""
    level = format_value(threshold, m.unit)
    if not m.has_interval:
        return Step("unresolved", _no_interval(m))
    bounds = f"{m.what} {m.value_text()} [{format_value(m.low, m.unit)}, {format_value(m.high, m.unit)}]"
    if m.low >= threshold:
        return Step("shown", f"{bounds}: the lower bound reaches {level}")
    if m.high < threshold:
        return Step("reversed", f"{bounds}: the upper bound stays below {level}")
    return Step("unresolved", f"{bounds}: the interval straddles {level}")


def at_most(m: Measured, limit: float) -> Step:
    """Is ``m`` within ``limit`` (upper bound at or below it)?"""
    level = format_value(limit, m.unit)
    if not m.has_interval:
        return Step("unresolved", _no_interval(m))
    bounds = f"{m.what} {m.value_text()} [{format_value(m.low, m.unit)}, {format_value(m.high, m.unit)}]"
    if m.high <= limit:
        return Step("shown", f"{bounds}: the upper bound is within {level}")
    if m.low > limit:
        return Step("reversed", f"{bounds}: the lower bound is beyond {level}")
    return Step("unresolved", f"{bounds}: the interval straddles {level}")


def combine(steps: Sequence[Step], *, shown: str = "", reversed_: str = "", unresolved: str = "") -> tuple[Verdict, str]:
    """The verdict of a claim made of ``steps`` and its reason.

    The reason leads with the steps that decided: the reversed ones for ``does_not_hold``, the
    unresolved ones for ``inconclusive``, every step for ``holds``. ``shown``, ``reversed_`` and
    ``unresolved`` are optional closing words for each verdict (the RECON threshold used, the scope).
    """
    if not steps:
        raise ValueError("a claim needs at least one step")
    against = [s.text for s in steps if s.outcome == "reversed"]
    open_ = [s.text for s in steps if s.outcome == "unresolved"]
    if against:
        verdict: Verdict = "does_not_hold"
        parts, tail = against, reversed_
    elif open_:
        verdict, parts, tail = "inconclusive", open_, unresolved
    else:
        verdict, parts, tail = "holds", [s.text for s in steps], shown
    reason = "; ".join(parts)
    return verdict, f"{reason} ({tail})" if tail else reason
