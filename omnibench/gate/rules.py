"""Gate rules: which way each metric should move, and how far it may move the wrong way (``docs/gate.md``).

A metric regresses when its new value is worse than the baseline's by more than
``abs + rel·|baseline|`` (worse: lower for a ``higher``-is-better metric, higher for a
``lower``-is-better one); with ``use_ci`` it must also lie outside the baseline's
confidence interval where the metric has one. A rules file adds rules in front of the
defaults (:data:`DEFAULT_RULES`): the first rule whose ``match`` (and ``method``) pattern
fits a metric gives its tolerance, or ``skip`` drops the metric from the gate::

    use_ci: false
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

from omnibench.config import read_yaml, validation_error
from omnibench.errors import OmnibenchError

#: Metrics (``fnmatch`` patterns) for which a lower value is better; all others: higher is better.
LOWER_IS_BETTER: tuple[str, ...] = (
    "false_positives: fp", "false_positives: fp_rate", "false_positives: fp_per_frame",
    "localisation: mean_centre_error_px", "pixel: fpr", "pixel: fnr", "pixel: pwc",
    "tracking: innovation_px", "tracking: matching_error_rate", "tracking: position_error_px",
    "tracking: position_error_m", "tracking: clear.idsw",
)
#: Metrics whose direction is not fixed by their name.
MOTP = "tracking: clear.motp"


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


#: Built-in tolerances: one point for rates and fractions, 5 % for pixel errors and counts.
DEFAULT_RULES: tuple[Rule, ...] = (
    Rule(match="detection rate *", abs=0.01),
    Rule(match="false_positives: fp_rate", abs=0.01),
    Rule(match="false_positives: *", rel=0.05),
    Rule(match="localisation: mean_centre_error_px", rel=0.05),
    Rule(match="localisation: *", abs=0.01),
    Rule(match="pixel: pwc", rel=0.05),
    Rule(match="pixel: *", abs=0.01),
    Rule(match="tracking: matching_error_rate", abs=0.01),
    Rule(match="tracking: clear.mota", abs=0.01),
    Rule(match="tracking: clear.idf1", abs=0.01),
    Rule(match="tracking: hota.*", abs=0.01),
    Rule(match="tracking: *", rel=0.05),
    Rule(match="*", rel=0.05),
)


class GateRules(BaseModel):
    """Rules of one gate (a rules file, or the defaults alone)."""

    model_config = ConfigDict(extra="forbid")

    use_ci: bool = Field(False, description="a regression must also leave the baseline's confidence interval")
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
            raise validation_error(exc, str(p)) from None

    def rule_for(self, method: str, metric: str) -> Rule:
        """The first rule (the file's, then the defaults) that applies."""
        for rule in (*self.rules, *DEFAULT_RULES):
            if rule.fits(method, metric):
                return rule
        raise AssertionError("the last default rule matches every metric")

    def gates(self, method: str) -> bool:
        """True when ``method`` is gated."""
        return self.methods is None or method in self.methods


def direction_of(metric: str, motp_unit: str | None = None) -> str:
    """``higher`` or ``lower``: which way ``metric`` improves (MOTP: IoU higher, pixel distance lower)."""
    if metric == MOTP:
        return "lower" if motp_unit == "px" else "higher"
    return "lower" if any(fnmatchcase(metric, p) for p in LOWER_IS_BETTER) else "higher"
