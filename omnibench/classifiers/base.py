"""The classifier interface: a component that learns from labelled blob features and keeps vehicles."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from omnibench.classifiers.svm import SvmModel


class Classifier(ABC):
    """Base class of the classifiers of ``registry.classifiers``.

    Subclasses take their parameters as typed keyword arguments of ``__init__`` (as detectors do) and
    turn a labelled feature set into a model (:meth:`fit`).
    """

    #: Display name used in reports.
    display_name: str = ""

    @abstractmethod
    def fit(self, features: np.ndarray, vehicle: np.ndarray) -> SvmModel:
        """A model trained on ``features`` (``(n, 4)``, :data:`~omnibench.classifiers.features.FEATURE_NAMES`)
        with the labels ``vehicle`` (bool per row)."""
