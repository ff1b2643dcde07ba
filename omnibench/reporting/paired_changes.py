"""Paired intervals of the changes between a baseline run and another run (``omnibench compare``).

For every changed rate that a metric family can split into units (detection rates per class
and bin, motion-state rates, FP rates: :meth:`omnibench.evaluation.family.MetricFamily.unit_counts`),
the per-unit counts of both runs are read from their stored job evaluations, restricted to the
clips both runs scored for that method, and the difference gets the paired bootstrap interval of
:func:`omnibench.evaluation.paired.paired_difference`, with the baseline's resamples, confidence
and seed (docs/metrics.md, Intervals). Other metrics (tracking, localisation, pixel metrics,
counts) have no paired interval.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from omnibench.errors import OmnibenchError
from omnibench.evaluation.bootstrap import cell_rng
from omnibench.evaluation.family import build
from omnibench.evaluation.paired import PairedDifference, paired_difference
from omnibench.rundir import RunDirectory, job_evaluations


def paired_intervals(base: RunDirectory, other: RunDirectory, wanted: Iterable[tuple[str, str]]
                     ) -> tuple[dict[tuple[str, str], PairedDifference], list[str]]:
    """The paired interval of every ``(method, metric)`` of ``wanted`` that has units in both runs, and notes.

    Returns
    -------
    tuple
        ``{(method, metric): PairedDifference}`` and the notes that say what could not be paired
        (a run whose job evaluations cannot be read, clips only one run scored).
    """
    by_method: dict[str, set[str]] = {}
    for method, metric in wanted:
        by_method.setdefault(method, set()).add(metric)
    if not by_method:
        return {}, []
    try:
        jobs_a, jobs_b = _jobs(base), _jobs(other)
    except OmnibenchError as exc:
        return {}, [f"no paired intervals: {exc.one_line()}"]
    settings = base.evaluation.settings
    families_b = {f.section: f for f in build(other.evaluation.settings)}
    out: dict[tuple[str, str], PairedDifference] = {}
    notes: list[str] = []
    for method, names in by_method.items():
        a, b = jobs_a.get(method, []), jobs_b.get(method, [])
        shared = {j.clip_id for j in a} & {j.clip_id for j in b}
        if not shared:
            continue
        only = sorted(({j.clip_id for j in a} | {j.clip_id for j in b}) - shared)
        if only:
            notes.append(f"{method}: paired intervals over the clips both runs scored (not {', '.join(only)})")
        a = [j for j in a if j.clip_id in shared]
        b = [j for j in b if j.clip_id in shared]
        for fam_a in build(settings):
            fam_b = families_b.get(fam_a.section)
            if fam_b is None:
                continue
            units_a, units_b = fam_a.unit_counts(a, names), fam_b.unit_counts(b, names)
            for name in sorted(set(units_a) & set(units_b)):
                out[(method, name)] = paired_difference(
                    units_a[name], units_b[name], resamples=settings.bootstrap,
                    confidence=settings.confidence, rng=cell_rng(settings.seed, f"paired|{name}"))
    return out, notes


def _jobs(run: RunDirectory) -> dict[str, list[Any]]:
    """The run's stored job evaluations by method label, in plan order."""
    grouped: dict[str, list[Any]] = {}
    for job in job_evaluations(run.path, [e.job_id for e in run.eval_jobs()]):
        grouped.setdefault(job.method_label, []).append(job)
    return grouped

