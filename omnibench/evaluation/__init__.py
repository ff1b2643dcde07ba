"""Evaluation: matching, detection rate vs distance, false positives, pixel and MOT metrics, timing (spec §7).

The metrics come in families, one module each under :mod:`omnibench.evaluation.families`
(contract: :mod:`omnibench.evaluation.family`); :func:`evaluate_job` scores one job and
:func:`combine` pools a run's jobs into the :class:`RunEvaluation` saved as ``metrics.json``.
"""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(
    __name__, api="JobEvaluation combine evaluate_job", family="JobInput Metric MetricFamily ReportTable",
    results="MethodEvaluation RunEvaluation metric_table", settings="EvaluationSettings")
