"""Evaluation: matching, detection rate vs distance, false positives, pixel and MOT metrics, timing (spec §7).

The metrics come in families, one module each under :mod:`omnibench.evaluation.families`
(contract: :mod:`omnibench.evaluation.family`); :func:`evaluate_job` scores one job and
:func:`combine` pools a run's jobs into the :class:`RunEvaluation` saved as ``metrics.json``.
"""

from omnibench.evaluation.api import JobEvaluation, combine, evaluate_job
from omnibench.evaluation.family import JobInput, Metric, MetricFamily, ReportTable
from omnibench.evaluation.results import MethodEvaluation, RunEvaluation, metric_table
from omnibench.evaluation.settings import EvaluationSettings

__all__ = ["EvaluationSettings", "JobEvaluation", "JobInput", "MethodEvaluation", "Metric", "MetricFamily",
           "ReportTable", "RunEvaluation", "combine", "evaluate_job", "metric_table"]
