"""A two-class support vector machine on standardised features, through OpenCV's ``cv2.ml`` ([S2] Sec. III-C).

OpenCV is already a dependency of omnibench (``opencv-contrib-python-headless``) and ``cv2.ml.SVM`` is the
libsvm C-SVC, so the classifier needs no new package (``docs/s2.md``, Why cv2.ml). The model keeps the
per-feature mean and scale it standardises with, and the trained ``cv2.ml.SVM``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np

from omnibench.errors import OmnibenchError

Kernel = Literal["rbf", "linear"]
_KERNELS = {"rbf": cv2.ml.SVM_RBF, "linear": cv2.ml.SVM_LINEAR}
#: Class ids of the two labels.
VEHICLE, NON_VEHICLE = 1, 0


@dataclass
class SvmModel:
    """A trained classifier: standardisation and SVM.

    Parameters
    ----------
    mean, scale : ndarray
        Per-feature mean and standard deviation of the training set (float64; a constant feature has scale 1).
    svm : cv2.ml.SVM
        The trained SVM on the standardised features.
    kernel : {"rbf", "linear"}
        Its kernel.
    c, gamma : float
        Its cost and RBF width.
    """

    mean: np.ndarray
    scale: np.ndarray
    svm: cv2.ml.SVM
    kernel: Kernel
    c: float
    gamma: float

    def standardise(self, features: np.ndarray) -> np.ndarray:
        """``(features - mean) / scale`` as float32."""
        return ((np.asarray(features, dtype=np.float64) - self.mean) / self.scale).astype(np.float32)

    def is_vehicle(self, features: np.ndarray) -> np.ndarray:
        """Boolean per row of ``features`` (``(n, k)``): classified as vehicle."""
        features = np.asarray(features, dtype=np.float32).reshape(-1, len(self.mean))
        if len(features) == 0:
            return np.zeros(0, dtype=bool)
        _, out = self.svm.predict(self.standardise(features))
        return out.ravel().astype(np.int64) == VEHICLE


def train_svm(features: np.ndarray, vehicle: np.ndarray, *, kernel: Kernel = "rbf", c: float = 1.0,
              gamma: float = 0.25) -> SvmModel:
    """Train on ``features`` (``(n, k)``) with labels ``vehicle`` (bool per row).

    RECON (``docs/s2.md``): the features are standardised by the training set's mean and standard
    deviation, and both classes are weighted inversely to their frequency (the training set is not
    balanced: most blobs are non-vehicles or vehicles, depending on the scene).

    Raises
    ------
    OmnibenchError
        When the training set lacks one of the two classes.
    """
    x = np.asarray(features, dtype=np.float64)
    y = np.asarray(vehicle, dtype=bool)
    n_vehicle, n_other = int(y.sum()), int((~y).sum())
    if n_vehicle == 0 or n_other == 0:
        raise OmnibenchError("classifier training", f"the training set needs both classes (got {n_vehicle} vehicles "
                                                    f"and {n_other} non-vehicles)")
    mean = x.mean(axis=0)
    scale = x.std(axis=0)
    scale[scale == 0] = 1.0
    svm = cv2.ml.SVM_create()
    svm.setType(cv2.ml.SVM_C_SVC)
    svm.setKernel(_KERNELS[kernel])
    svm.setC(float(c))
    if kernel == "rbf":
        svm.setGamma(float(gamma))
    n = len(y)
    weights = np.array([[n / (2.0 * n_other)], [n / (2.0 * n_vehicle)]], dtype=np.float64)  # classes 0, 1
    svm.setClassWeights(weights)
    svm.setTermCriteria((cv2.TERM_CRITERIA_MAX_ITER + cv2.TERM_CRITERIA_EPS, 10000, 1e-6))
    labels = np.where(y, VEHICLE, NON_VEHICLE).astype(np.int32)
    model = SvmModel(mean, scale, svm, kernel, float(c), float(gamma))
    svm.train(model.standardise(x), cv2.ml.ROW_SAMPLE, labels)
    return model
