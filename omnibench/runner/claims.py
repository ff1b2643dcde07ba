"""The claims of [P] decided on a run's combined evaluation, and re-decided under every reading it made.

The runner calls :func:`decide_claims` after combining (``docs/robustness.md``): the default reading
decides each verdict; the readings that change only how the stored numbers are read (object or frame
level, [P]'s or the one-to-one FP rate) are decided on the same evaluation and recorded beside it.
Once the readings are made (``omnibench.runner.readings``), :func:`with_made_readings` decides the
re-scoring readings on their own evaluations and takes each re-run reading's verdicts from its run.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

from omnibench.evaluation.claims import Verdict
from omnibench.evaluation.results import RunEvaluation
from omnibench.paper.engine import decide, with_readings
from omnibench.paper.reading_record import ReadingsRecord
from omnibench.paper.readings import DEFAULT, rescoring_readings
from omnibench.paper.roles import MethodRoles
from omnibench.rundir import METRICS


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


def with_made_readings(result: RunEvaluation, record: ReadingsRecord, run_dir: Path, roles: MethodRoles,
                       load: tuple[float | None, int | None]) -> RunEvaluation:
    """``result`` with its claims re-decided under every reading of ``record`` that finished.

    A re-scoring reading is decided on its own ``metrics.json`` with the default claims engine; a
    re-run reading's verdicts are those its own run decided (its default reading). A failed reading
    is left out (the run's failures name it).
    """
    rescored = {}
    rerun: dict[str, dict[str, Verdict]] = {}
    for made in record.readings:
        if made.status != "done" or made.metrics is None or made.id == DEFAULT.id:
            continue
        if made.kind == "rescore":
            if made.metrics != METRICS:
                rescored[made.id] = RunEvaluation.load(Path(run_dir) / made.metrics)
        else:
            rerun[made.id] = {c.id: c.verdict for c in RunEvaluation.load(Path(run_dir) / made.metrics).claims}
    decided = decide_claims(result, roles, load, rescored)
    claims = decided.claims
    if rerun:
        claims = [replace(c, readings={**(c.readings or {DEFAULT.id: c.verdict}),
                                       **{rid: verdicts[c.id] for rid, verdicts in rerun.items() if c.id in verdicts}})
                  for c in claims]
    return replace(decided, claims=claims)
