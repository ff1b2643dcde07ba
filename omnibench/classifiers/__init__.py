"""Classifiers: a stage between a detector and its trackers that keeps some of the detections.

[S2] Sec. III-C classifies each moving blob as vehicle or non-vehicle with a support vector machine and
feeds only the vehicles to the tracker. A classifier registers itself with
``@registry.classifiers.register("name")`` in a module of this package (the registry imports every
module of it); :class:`~omnibench.classifiers.classified.ClassifiedDetector` wraps a detector and a
trained model into a detector whose outputs keep the detections classified as vehicles (``docs/s2.md``).
"""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.classifiers.classified import ClassifiedDetector as ClassifiedDetector
    from omnibench.classifiers.features import FEATURE_NAMES as FEATURE_NAMES
    from omnibench.classifiers.features import blob_features as blob_features
    from omnibench.classifiers.model_file import load_model as load_model
    from omnibench.classifiers.model_file import save_model as save_model
    from omnibench.classifiers.svm import SvmModel as SvmModel
    from omnibench.classifiers.svm import train_svm as train_svm
else:
    __all__, __getattr__, __dir__ = attach(__name__, classified="ClassifiedDetector",
                                           features="FEATURE_NAMES blob_features",
                                           model_file="load_model save_model", svm="SvmModel train_svm")
