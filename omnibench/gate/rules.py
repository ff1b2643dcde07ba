"""Gate rules: which way each metric should move, and how far it may move the wrong way (``docs/gate.md``).

A metric regresses when its new value is worse than the baseline's by more than
``abs + rel·|baseline|`` (worse: lower for a ``higher``-is-better metric, higher for a
``lower``-is-better one); with ``use_ci`` it must also lie outside the baseline's
confidence interval where the metric has one. A rate's tolerance is at least the sampling
tolerance of the units behind it (:mod:`omnibench.gate.sampling`; ``sampling: false`` keeps
the fixed tolerances alone). Each metric family declares the direction
and default tolerance of its metrics (:class:`omnibench.evaluation.family.Metric`; 5 %
for a metric no family declares). A rules file adds rules in front of those defaults:
the first rule whose ``match`` (and ``method``) pattern fits a metric gives its
tolerance, or ``skip`` drops the metric from the gate::

    use_ci: false
    sampling: true
    methods: [proposed, proposed+paper_kalman]   # gate only these (default: every method of the baseline)
    rules:
      - match: "detection rate (frame) *"
        abs: 0.02
      - match: "pixel: *"
        skip: true

Patterns are shell-style (``fnmatch``), matched against the metric names ``omnibench
compare`` prints.
"""

from __future__ import annotations

from fnmatch import fnmatchcase
from pathlib import Path

import pydantic
from pydantic import BaseModel, ConfigDict, Field

from omnibench.config import validation_error
from omnibench.errors import OmnibenchError
from omnibench.evaluation.family import tolerance_of
from omnibench.storage import read_yaml


class Rule(BaseModel):
    """The tolerance of the metrics a pattern matches."""

    model_config = ConfigDict(extra="forbid")

    match: str = Field(description="fnmatch pattern of metric names")
    method: str = Field("*", description="fnmatch pattern of method labels")
    abs: float = Field(0.0, ge=0, description="absolute tolerance in the metric's unit")
    rel: float = Field(0.0, ge=0, description="tolerance as a fraction of |baseline|")
    skip: bool = Field(False, description="leave these metrics out of the gate")

    def fits(self, method: str, metric: str) -> bool:
        """True when this rule applies to ``metric`` of ``method``."""
        return fnmatchcase(metric, self.match) and fnmatchcase(method, self.method)


class GateRules(BaseModel):
    """Rules of one gate (a rules file, or the defaults alone)."""

    model_config = ConfigDict(extra="forbid")

    use_ci: bool = Field(False, description="a regression must also leave the baseline's confidence interval")
    sampling: bool = Field(True, description="a rate's tolerance is at least its sampling tolerance (docs/gate.md)")
    methods: list[str] | None = Field(None, description="gate only these method labels")
    rules: list[Rule] = Field(default_factory=list, description="rules tried before the defaults")

    @classmethod
    def load(cls, path: str | Path) -> GateRules:
        """Read a rules YAML file (one-line errors naming the file and key)."""
        p = Path(path)
        raw = read_yaml(p, "rules file")
        if raw is None:
            return cls()
        if not isinstance(raw, dict):
            raise OmnibenchError(str(p), "a rules file must be a mapping (use_ci, methods, rules)")
        try:
            return cls.model_validate(raw)
        except pydantic.ValidationError as exc:
            raise validation_error(exc, str(p), cls) from None

    def rule_for(self, method: str, metric: str) -> Rule:
        """The first rule of the file that applies, else the metric's default tolerance (its family's)."""
        for rule in self.rules:
            if rule.fits(method, metric):
                return rule
        tol_abs, tol_rel = tolerance_of(metric)
        return Rule(match=metric, abs=tol_abs, rel=tol_rel)

    def gates(self, method: str) -> bool:
        """True when ``method`` is gated."""
        return self.methods is None or method in self.methods
