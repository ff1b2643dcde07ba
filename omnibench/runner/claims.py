"""The claims of [P] decided on a run's combined evaluation, under every reading that needs no re-scoring.

The runner calls :func:`decide_claims` after combining (``docs/robustness.md``): the default reading
decides each verdict; the readings that change only how the stored numbers are read (object or frame
level, [P]'s or the one-to-one FP rate) are decided on the same evaluation and recorded beside it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

from omnibench.evaluation.results import RunEvaluation
from omnibench.paper.engine import decide, with_readings
from omnibench.paper.readings import DEFAULT, rescoring_readings
from omnibench.paper.roles import MethodRoles


def decide_claims(result: RunEvaluation, roles: MethodRoles, load: tuple[float | None, int | None],
                  rescored: Mapping[str, RunEvaluation] | None = None) -> RunEvaluation:
    """``result`` with [P]'s claims decided and each claim's verdict under every reading made.

    Parameters
    ----------
    result : RunEvaluation
        The run's combined evaluation under its own settings.
    roles : MethodRoles
        The config's ``paper_roles``.
    load : tuple
        ``(load average, CPUs)`` while the detectors ran (``(None, None)`` if not recorded).
    rescored : mapping, optional
        Reading id -> the run re-scored under that reading's evaluation overrides; readings without
        overrides are decided on ``result`` itself, readings missing from both are left out.
    """
    load_average, cpus = load
    rescored = dict(rescored or {})
    by_reading = {}
    for reading in rescoring_readings():
        if reading.evaluation and reading.id not in rescored:
            continue
        evaluation = rescored.get(reading.id, result)
        by_reading[reading.id] = decide(evaluation, roles, reading=reading, load_average=load_average, cpus=cpus)
    claims = by_reading[DEFAULT.id]
    return replace(result, claims=with_readings(claims, by_reading) if len(by_reading) > 1 else claims)
