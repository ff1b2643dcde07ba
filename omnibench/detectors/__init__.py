"""Detectors: the paper's (``proposed``), the reconstructed comparison methods and the baselines (``docs/reconstructions.md``).

The paper's detector (``proposed``), the reconstructed comparison methods (``con1``,
``con2``, ``con3``) and the baselines (``mog2``, ``knn``, ``frame_difference``, ``mog``,
``gmg``, ``cnt``, ``gsoc``, ``lsbp``) and the motion-field detectors of ``docs/reconstructions.md#detectors-of-the-related-papers``
(``s1_block_motion``, ``s2_egomotion_mog``, ``s3_horn_schunck``) all share
:mod:`omnibench.detectors.frontend` and :mod:`omnibench.detectors.backend`. Each
registers itself with ``@registry.detectors.register``; the registry imports every
module of this package, so there is no import list. Each says what it is in
``method_kind``.
"""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.detectors.base import Detection as Detection
    from omnibench.detectors.base import Detector as Detector
    from omnibench.detectors.base import DetectorOutput as DetectorOutput
    from omnibench.detectors.base import MethodKind as MethodKind
    from omnibench.detectors.pipeline import PipelineDetector as PipelineDetector
    from omnibench.detectors.pipeline import with_common_parameters as with_common_parameters
else:
    __all__, __getattr__, __dir__ = attach(__name__, base="Detection Detector DetectorOutput MethodKind",
                                           pipeline="PipelineDetector with_common_parameters")
