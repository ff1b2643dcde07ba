"""The stored classifier: one JSON document, never pickle, verified by its SHA-256 when read (``docs/s2.md``).

The document holds the feature names, the standardisation and OpenCV's own YAML text of the SVM (its
support vectors and coefficients); nothing in it executes. :func:`save_model` writes it atomically
through :mod:`omnibench.storage` and returns its digest; :func:`load_model` refuses a file whose
digest differs from the one recorded when it was made, or whose content is not a model, in one
``OmnibenchError`` naming the file.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import cv2
import numpy as np

from omnibench import storage
from omnibench.classifiers.features import FEATURE_NAMES
from omnibench.classifiers.svm import SvmModel
from omnibench.errors import OmnibenchError

#: Version of the document's layout.
MODEL_FORMAT = 1


def model_text(model: SvmModel) -> str:
    """The JSON document of ``model``."""
    fs = cv2.FileStorage(".yaml", cv2.FILE_STORAGE_WRITE | cv2.FILE_STORAGE_MEMORY)
    model.svm.write(fs)
    doc = {"format": MODEL_FORMAT, "kind": "svm", "features": list(FEATURE_NAMES),
           "mean": [float(v) for v in model.mean], "scale": [float(v) for v in model.scale],
           "kernel": model.kernel, "c": model.c, "gamma": model.gamma, "opencv_svm": fs.releaseAndGetString()}
    return json.dumps(doc, indent=1, sort_keys=True) + "\n"


def save_model(path: Path, model: SvmModel) -> str:
    """Write ``model`` to ``path`` (atomic) and return the file's SHA-256 (hex)."""
    text = model_text(model)
    storage.write_text(Path(path), text)
    return hashlib.sha256(text.encode()).hexdigest()


def load_model(path: Path, sha256: str) -> SvmModel:
    """Read the model at ``path``, refusing it unless its SHA-256 is ``sha256`` and it is a model document.

    Raises
    ------
    OmnibenchError
        ``<path>: ...`` when the file is missing, damaged (digest differs) or not a model.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise OmnibenchError(str(path), f"cannot read the classifier model: {exc.strerror or exc}") from None
    found = hashlib.sha256(data).hexdigest()
    if found != sha256:
        raise OmnibenchError(str(path), f"damaged classifier model: SHA-256 {found[:12]}..., recorded {sha256[:12]}...")
    doc = storage.read_json(path)
    try:
        if doc["format"] != MODEL_FORMAT or doc["kind"] != "svm" or tuple(doc["features"]) != FEATURE_NAMES:
            raise ValueError("unknown layout or features")
        mean = np.array(doc["mean"], dtype=np.float64)
        scale = np.array(doc["scale"], dtype=np.float64)
        if mean.shape != (len(FEATURE_NAMES),) or scale.shape != mean.shape or not np.all(scale > 0):
            raise ValueError("bad standardisation")
        fs = cv2.FileStorage(str(doc["opencv_svm"]), cv2.FILE_STORAGE_READ | cv2.FILE_STORAGE_MEMORY)
        svm = cv2.ml.SVM_create()
        svm.read(fs.root())
        if not svm.isTrained() or svm.getVarCount() != len(FEATURE_NAMES):
            raise ValueError("the SVM is not trained on the features")
        return SvmModel(mean, scale, svm, doc["kernel"], float(doc["c"]), float(doc["gamma"]))
    except (KeyError, TypeError, ValueError, cv2.error) as exc:
        raise OmnibenchError(str(path), f"not a classifier model: {exc}") from None
