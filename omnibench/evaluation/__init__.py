"""Evaluation: matching, detection rate vs distance, false positives, pixel and MOT metrics, timing.

Importing the package registers the metric families (:mod:`omnibench.evaluation.families`)
in ``omnibench.registry.metrics``.
"""

from omnibench.evaluation import families

__all__ = ["families"]
