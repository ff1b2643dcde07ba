"""``s2_svm``: [S2]'s vehicle / non-vehicle support vector machine on blob features ([S2] Sec. III-C, IV-A)."""

from __future__ import annotations

from typing import Annotated

import numpy as np
from pydantic import Field

from omnibench import registry
from omnibench.classifiers.base import Classifier
from omnibench.classifiers.svm import Kernel, SvmModel, train_svm


@registry.classifiers.register("s2_svm")
class S2Svm(Classifier):
    """[S2]'s SVM: vehicle or not from size, aspect ratio, width and solidity (RECON kernel and scaling).

    [S2] Sec. IV-A names the features and the method but neither the kernel nor its parameters;
    RECON (``docs/s2.md``): an RBF C-SVC on standardised features with class weights inverse to the
    class frequencies.

    Parameters
    ----------
    kernel : {"rbf", "linear"}
        SVM kernel.
    c : float
        Cost of a misclassified training blob.
    gamma : float
        RBF width (ignored by the linear kernel); 0.25 is one over the number of features.
    """

    display_name = "[S2] SVM (RECON)"

    def __init__(self, kernel: Kernel = "rbf", c: Annotated[float, Field(gt=0, le=1e6)] = 1.0,
                 gamma: Annotated[float, Field(gt=0, le=1e6)] = 0.25) -> None:
        self.kernel: Kernel = kernel
        self.c = c
        self.gamma = gamma

    def fit(self, features: np.ndarray, vehicle: np.ndarray) -> SvmModel:
        """Train the SVM (:func:`~omnibench.classifiers.svm.train_svm`)."""
        return train_svm(features, vehicle, kernel=self.kernel, c=self.c, gamma=self.gamma)
