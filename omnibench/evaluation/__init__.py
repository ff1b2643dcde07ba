"""Evaluation: matching, detection rate vs distance, false positives, pixel and MOT metrics, timing (``docs/metrics.md``).

The metrics come in families, one module each under :mod:`omnibench.evaluation.families`
(contract: :mod:`omnibench.evaluation.family`); :func:`evaluate_job` scores one job and
:func:`combine` pools a run's jobs into the :class:`RunEvaluation` saved as ``metrics.json``.
"""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.evaluation.api import JobEvaluation as JobEvaluation
    from omnibench.evaluation.api import combine as combine
    from omnibench.evaluation.api import evaluate_job as evaluate_job
    from omnibench.evaluation.family import JobInput as JobInput
    from omnibench.evaluation.family import Metric as Metric
    from omnibench.evaluation.family import MetricFamily as MetricFamily
    from omnibench.evaluation.family import ReportTable as ReportTable
    from omnibench.evaluation.results import MethodEvaluation as MethodEvaluation
    from omnibench.evaluation.results import RunEvaluation as RunEvaluation
    from omnibench.evaluation.results import metric_table as metric_table
    from omnibench.evaluation.settings import EvaluationSettings as EvaluationSettings
else:
    __all__, __getattr__, __dir__ = attach(
        __name__, api="JobEvaluation combine evaluate_job", family="JobInput Metric MetricFamily ReportTable",
        results="MethodEvaluation RunEvaluation metric_table", settings="EvaluationSettings")
