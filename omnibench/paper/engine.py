"""The one engine that decides every declared claim of [P] on a run (``docs/robustness.md``).

:func:`decide` applies each :class:`~omnibench.paper.claims.ClaimSpec` of
:data:`~omnibench.paper.claims.CLAIMS` to a run's typed evaluation under one reading;
:func:`with_readings` records, claim by claim, the verdict of every reading the run made, so that the
report can say "holds in k of n readings".
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace

from omnibench.evaluation.claims import Claim, Verdict
from omnibench.evaluation.results import RunEvaluation
from omnibench.paper.claims import CLAIMS, ClaimSpec
from omnibench.paper.quantities import RunView
from omnibench.paper.readings import DEFAULT, Reading
from omnibench.paper.roles import MethodRoles
from omnibench.paper.rules import Facts


def decide(evaluation: RunEvaluation, roles: MethodRoles | None = None, *, reading: Reading = DEFAULT,
           load_average: float | None = None, cpus: int | None = None,
           specs: Sequence[ClaimSpec] = CLAIMS) -> list[Claim]:
    """Every claim of ``specs`` decided on ``evaluation``.

    Parameters
    ----------
    evaluation : RunEvaluation
        The run's combined evaluation (its ``by_clip`` gives the tracking figures their intervals).
    roles : MethodRoles, optional
        Which labels play [P]'s methods (default: the built-in names).
    reading : Reading
        The reading decided under (its ``level`` and ``fp_rate``; its evaluation overrides are already
        in ``evaluation``).
    load_average, cpus : float and int, optional
        The machine's load while the detectors ran (the real-time claim reports it).
    specs : sequence of ClaimSpec
        The claims (default: all of [P]'s).

    Returns
    -------
    list of Claim
        In the order of ``specs``.
    """
    roles = roles or MethodRoles()
    view = RunView(evaluation)
    facts = Facts(level=reading.level, fp_reading=reading.fp_rate, load_average=load_average, cpus=cpus)
    out = []
    for spec in specs:
        decision = spec.rule.decide(view, roles, facts)
        out.append(Claim(spec.id, spec.sentence, spec.source, decision.verdict, decision.reason,
                         list(decision.measured), spec.timing))
    return out


def with_readings(claims: Sequence[Claim], by_reading: Mapping[str, Sequence[Claim]]) -> list[Claim]:
    """``claims`` with each one's verdict under every reading of ``by_reading`` (reading id -> its claims)."""
    out = []
    for claim in claims:
        verdicts: dict[str, Verdict] = {}
        for reading_id, other in by_reading.items():
            for c in other:
                if c.id == claim.id:
                    verdicts[reading_id] = c.verdict
        out.append(replace(claim, readings=verdicts))
    return out
