"""Making a run's readings of [P]: re-score its detections, re-run it under changed processing (``docs/robustness.md``).

After a run's own evaluation is combined, :func:`make_readings` makes

* every **re-scoring** reading of :func:`omnibench.paper.readings.rescoring_readings` (unless
  ``robustness.rescore`` is false): a reading that overrides evaluation settings has the run's
  detect jobs evaluated again under them (evaluation jobs of their own, identified by the
  settings, cached like any job; the detect jobs are the run's), combined into
  ``readings/<id>/metrics.json``; a reading that changes only the level deciding a claim points
  to the run's ``metrics.json`` (the claims engine applies the level);
* every **re-run** reading listed in ``robustness.readings``: a run of its own in
  ``readings/<id>/``, made by the same runner on the same executor and cache
  (:mod:`omnibench.runner.reading_configs`, :mod:`omnibench.runner.tuning`);

and records them in ``readings.json`` (:class:`~omnibench.paper.reading_record.ReadingsRecord`),
rewritten after each reading. The claims of each reading are whatever
:func:`omnibench.evaluation.api.combine` computes from its metrics.

A reading that fails is recorded as failed with the reason, and its failures join the run's
(the run then ends ``failed``), so a missing reading never passes unnoticed. Job counts of the
readings are added to the run's.

This module does not own the executor: the runner hands it its stages (:class:`ReadingStages`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from omnibench.config import LoadedConfig
from omnibench.errors import OmnibenchError, StorageError
from omnibench.evaluation.settings import EvaluationSettings
from omnibench.paper.reading_record import ReadingResult, ReadingsRecord, reading_dir
from omnibench.paper.readings import DEFAULT, READINGS, Reading, rescoring_readings
from omnibench.rundir import METRICS
from omnibench.runner.outcome import Failure, RunOutcome, describe
from omnibench.runner.plan import EvalJob, Plan, evaluation_jobs
from omnibench.runner.reading_configs import relative, rerun_config, rescore_settings
from omnibench.runner.tuning import calibration_plan, choose, tuned_config

#: Suffix of the calibration run's folder of a reading that tunes thresholds (``readings/<id>-calibration``).
CALIBRATION_SUFFIX = "-calibration"


@dataclass(frozen=True)
class CombineRequest:
    """Combine the evaluation jobs ``jobs`` (plan order) under ``settings`` into ``out_dir/metrics.json``."""

    reading: str
    jobs: tuple[str, ...]
    settings: EvaluationSettings
    out_dir: Path


@dataclass(frozen=True)
class ReadingStages:
    """What the readings need of the runner, bound to its executor, cache and run directory.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(settings, jobs, stage title, outcome)``: evaluate jobs into the run directory,
        counting and recording failures in ``outcome``.
    combine : callable
        ``combine(requests)``: reading id -> error text, or None when its metrics were written.
    run : callable
        ``run(config, run_dir)``: a run of its own in ``run_dir``.
    log, warn : callable
        Progress messages.
    """

    evaluate: Callable[[EvaluationSettings, list[EvalJob], str, RunOutcome], None]
    combine: Callable[[list[CombineRequest]], dict[str, str | None]]
    run: Callable[[LoadedConfig, Path], RunOutcome]
    log: Callable[[str], None]
    warn: Callable[[str], None]


def make_readings(loaded: LoadedConfig, plan: Plan, run_dir: Path, outcome: RunOutcome,
                  stages: ReadingStages) -> ReadingsRecord | None:
    """Make the readings the config asks for (module docstring); None when it asks for none."""
    rob = loaded.config.robustness_settings
    if not rob.rescore and not rob.readings:
        return None
    main_jobs = tuple(j.job_id for j in plan.eval_jobs)
    record = ReadingsRecord((ReadingResult(DEFAULT.id, DEFAULT.kind, DEFAULT.level, "done", metrics=METRICS,
                                           jobs=main_jobs),))
    record.save(run_dir)
    if rob.rescore:
        for result in _rescore(loaded, plan, run_dir, outcome, stages):
            record = record.with_result(result)
        record.save(run_dir)
    for r in READINGS:
        if r.id in rob.readings:
            result = _rerun(loaded, r, run_dir, outcome, stages)
            if result.status == "failed":
                stages.warn(f"reading {r.id} failed: {result.reason}")
            record = record.with_result(result)
            record.save(run_dir)
    return record


def rescoring_evaluations(loaded: LoadedConfig) -> int:
    """How many stages of evaluation jobs the re-scoring readings of ``loaded`` add (each reading that overrides
    evaluation settings evaluates every detect job again; none with ``robustness.rescore`` false)."""
    if not loaded.config.robustness_settings.rescore:
        return 0
    return sum(1 for r in rescoring_readings() if r.id != DEFAULT.id and r.evaluation)


def _failed(reading: Reading, reason: str, outcome: RunOutcome, **known) -> ReadingResult:
    outcome.failures.append(Failure(f"reading {reading.id}", "-", f"reading {reading.id}", reason))
    return ReadingResult(reading.id, reading.kind, reading.level, "failed", reason=reason, **known)


def _rescore(loaded: LoadedConfig, plan: Plan, run_dir: Path, outcome: RunOutcome,
             stages: ReadingStages) -> list[ReadingResult]:
    """Every re-scoring reading but the default: evaluations under its settings, then all combinations at once."""
    main_jobs = tuple(j.job_id for j in plan.eval_jobs)
    done: dict[str, ReadingResult] = {}
    pending: list[tuple[Reading, CombineRequest, dict]] = []
    for r in rescoring_readings():
        if r.id == DEFAULT.id:
            continue
        if not r.evaluation:  # the level only: the run's own metrics
            done[r.id] = ReadingResult(r.id, r.kind, r.level, "done", metrics=METRICS, jobs=main_jobs)
            continue
        try:
            settings, changes = rescore_settings(loaded.config.evaluation, r, loaded.source)
        except OmnibenchError as exc:
            done[r.id] = _failed(r, describe(exc), outcome)
            continue
        jobs = evaluation_jobs(plan, settings)
        scratch = RunOutcome(run_dir, "running")
        stages.evaluate(settings, jobs, f"evaluating (reading {r.id})", scratch)
        _merge(outcome, scratch, r.id)
        request = CombineRequest(r.id, tuple(j.job_id for j in jobs), settings, reading_dir(run_dir, r.id))
        known = {"changes": changes, "jobs": request.jobs, "jobs_computed": scratch.computed,
                 "jobs_reused": scratch.reused,
                 "reason": f"{len(scratch.failures)} of {len(jobs)} evaluation jobs failed" if scratch.failures else ""}
        pending.append((r, request, known))
    errors = stages.combine([req for _, req, _ in pending]) if pending else {}
    for r, req, known in pending:
        error = errors.get(r.id, "not combined")
        if error is None:
            done[r.id] = ReadingResult(r.id, r.kind, r.level, "done",
                                       metrics=relative(req.out_dir / METRICS, run_dir), **known)
        else:
            done[r.id] = _failed(r, error, outcome, **{k: v for k, v in known.items() if k != "reason"})
    return [done[r.id] for r in rescoring_readings() if r.id in done]


def _merge(outcome: RunOutcome, part: RunOutcome, reading_id: str) -> None:
    """Add a reading's job counts and failures to the run's (failures name the reading)."""
    outcome.computed += part.computed
    outcome.reused += part.reused
    outcome.failures.extend(Failure(f.job, f.clip, f"{f.component} (reading {reading_id})", f.error)
                            for f in part.failures)


def _rerun(loaded: LoadedConfig, r: Reading, run_dir: Path, outcome: RunOutcome,
           stages: ReadingStages) -> ReadingResult:
    """A re-run reading as a run of its own in ``readings/<id>/`` (tuning first for ``tune_thresholds``)."""
    sub_dir = reading_dir(run_dir, r.id)
    calibration = None
    computed = reused = 0
    try:
        if r.tune_thresholds:
            cal_dir = reading_dir(run_dir, r.id + CALIBRATION_SUFFIX)
            plan = calibration_plan(loaded, r.id + CALIBRATION_SUFFIX)
            stages.log(f"reading {r.id}: calibration run on {plan.clip} (never scored) in {cal_dir}")
            cal = stages.run(plan.loaded, cal_dir)
            _merge(outcome, cal, r.id)
            computed, reused = cal.computed, cal.reused
            if cal.metrics is None:
                return _failed(r, "the calibration run wrote no metrics", outcome, run=relative(cal_dir, run_dir))
            calibration, chosen = choose(plan, cal.metrics, relative(cal_dir, run_dir))
            stages.log(f"reading {r.id}: chosen " + ", ".join(f"{k} = {v}" for k, v in chosen.items()))
            derived = tuned_config(loaded, plan, chosen, r.id)
        else:
            derived = rerun_config(loaded, r)
        stages.log(f"reading {r.id}: a run of its own in {sub_dir}")
        sub = stages.run(derived.loaded, sub_dir)
    except StorageError:  # nothing can be written: the run stops, not just this reading
        raise
    except Exception as exc:  # a bad reading (or a bug in one) must not lose the run's own results
        return _failed(r, describe(exc), outcome, calibration=calibration, jobs_computed=computed,
                       jobs_reused=reused)
    _merge(outcome, sub, r.id)
    known = {"changes": derived.changes, "unchanged": derived.unchanged, "run": relative(sub_dir, run_dir),
             "jobs_computed": computed + sub.computed, "jobs_reused": reused + sub.reused, "calibration": calibration}
    if sub.metrics is None:
        return _failed(r, "its run wrote no metrics", outcome, **known)
    reason = f"{len(sub.failures)} of its jobs failed (its manifest lists them)" if sub.failures else ""
    return ReadingResult(r.id, r.kind, r.level, "done", reason=reason, metrics=relative(sub_dir / METRICS, run_dir),
                         **known)
