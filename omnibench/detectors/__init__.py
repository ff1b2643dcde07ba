"""Detectors: the paper's (``proposed``), the reconstructed comparison methods and the baselines (spec §2, §6).

The paper's detector (``proposed``), the reconstructed comparison methods (``con1``,
``con2``, ``con3``) and the baselines (``mog2``, ``knn``, ``frame_difference``, ``mog``,
``gmg``, ``cnt``, ``gsoc``, ``lsbp``) and the motion-field detectors of spec §6
(``s1_block_motion``, ``s2_egomotion_mog``, ``s3_horn_schunck``) all share
:mod:`omnibench.detectors.frontend` and :mod:`omnibench.detectors.backend`. Each
registers itself with ``@registry.detectors.register``; the registry imports every
module of this package, so there is no import list. Each says what it is in
``method_kind``.
"""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(__name__, base="Detection Detector DetectorOutput MethodKind",
                                       pipeline="PipelineDetector with_common_parameters")
