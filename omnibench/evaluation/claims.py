"""The stored form of a claim's verdict: what was measured, the verdict and its reason (``docs/metrics.md``, Claims).

The claims themselves, their rules and the engine that decides them belong to :mod:`omnibench.paper`
(above evaluation); this module holds only the typed records a run's ``metrics.json`` carries, so
that evaluation results, reports and the gate can read verdicts without knowing how they were made.

Four verdicts (``docs/robustness.md``):

* ``holds``: the evidence supports the claim (intervals separate in the claimed order, or lie on the
  claimed side of a threshold);
* ``does_not_hold``: the evidence contradicts it (intervals separate in the reverse order, or lie on the
  wrong side of the threshold);
* ``inconclusive``: the run measured the quantity but cannot decide (overlapping intervals, too few
  units for an interval, an interval that straddles the threshold);
* ``not_testable``: the quantity is absent from the run (a method, a tracker, a lighting event or a
  motion state it does not have).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any, Literal, get_args

Verdict = Literal["holds", "does_not_hold", "inconclusive", "not_testable"]
#: The verdicts in the order reports list them.
VERDICTS: tuple[Verdict, ...] = get_args(Verdict)


@dataclass(frozen=True, slots=True)
class Measured:
    """One measured value of a claim: who, what, the value and its interval (NaN when there is none).

    ``n`` is the number of independent units behind the value (objects, frames, clips), ``role``
    says whether the value decided the verdict (``decides``) or is shown beside it (``detail``).
    """

    what: str
    value: float
    low: float = math.nan
    high: float = math.nan
    unit: str = ""
    n: int | None = None
    role: Literal["decides", "detail"] = "decides"

    @property
    def has_interval(self) -> bool:
        """True when both bounds are finite."""
        return math.isfinite(self.low) and math.isfinite(self.high)

    def value_text(self) -> str:
        """The value alone in its unit (percent for fractions): ``43.7 %``, ``2.71 px``."""
        return format_value(self.value, self.unit)

    def text(self) -> str:
        """``what: value [low, high]`` in the unit (percent for fractions); ``(n = ...)`` without an interval."""
        if self.has_interval:
            if self.unit == "%":
                bounds = f" [{100 * self.low:.1f}, {100 * self.high:.1f}]"
            else:
                bounds = f" [{self.low:.2f}, {self.high:.2f}]"
        else:
            bounds = "" if self.n is None else f" (n = {self.n}, no interval)"
        return f"{self.what}: {self.value_text()}{bounds}"


def format_value(value: float, unit: str) -> str:
    """A value in its unit: fractions as percent with one decimal, others with two; ``n/a`` for NaN."""
    if value is None or not math.isfinite(value):
        return "n/a"
    if unit == "%":
        return f"{100 * value:.1f} %"
    return f"{value:.2f} {unit}".rstrip()


@dataclass(frozen=True, slots=True)
class Claim:
    """One claim of [P] with its verdict (a row of ``metrics.json``'s ``claims``).

    Parameters
    ----------
    id : str
        Stable identifier (``table1_fp_below_conventional``).
    claim : str
        The statement, as [P] makes it.
    source : str
        Where [P] makes it (``[P] Table 1``).
    verdict : Verdict
        One of the four verdicts (module docstring).
    reason : str
        What was measured, in plain words, and why that gives the verdict.
    measured : list of Measured
        The values behind the verdict (and shown beside it).
    timing : bool
        A claim decided by measured time, which varies between machines and runs (every other
        verdict is a function of the config and seed alone).
    readings : dict
        Reading id -> the verdict under that reading (``docs/robustness.md``), the default reading
        included; empty when the run made no other reading.
    """

    id: str
    claim: str
    source: str
    verdict: Verdict
    reason: str
    measured: list[Measured] = field(default_factory=list)
    timing: bool = False
    readings: dict[str, Verdict] = field(default_factory=dict)

    @property
    def holds_in(self) -> tuple[int, int]:
        """``(k, n)``: the readings in which the claim holds, and the readings made."""
        return sum(v == "holds" for v in self.readings.values()), len(self.readings)

    def robustness_text(self) -> str:
        """``holds in 4 of 6 readings``; empty when no reading was made or none could test the claim."""
        k, n = self.holds_in
        if not n or all(v == "not_testable" for v in self.readings.values()):
            return ""
        return f"holds in {k} of {n} readings"

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (NaN kept; the writer turns it into null)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Claim:
        """Rebuild a claim from :meth:`to_dict` output (nulls read back as NaN)."""
        measured = [_measured_from(m) for m in data.get("measured", [])]
        readings = {str(k): v for k, v in (data.get("readings") or {}).items()}
        return cls(id=data["id"], claim=data["claim"], source=data["source"], verdict=data["verdict"],
                   reason=data["reason"], measured=measured, timing=bool(data.get("timing", False)),
                   readings=readings)


def _measured_from(data: Mapping[str, Any]) -> Measured:
    """A :class:`Measured` from its JSON form (a null value or bound read back as NaN)."""
    fields: dict[str, Any] = {k: (math.nan if v is None and k in ("value", "low", "high") else v)
                              for k, v in data.items()}
    return Measured(**fields)
