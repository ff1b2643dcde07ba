"""Detectors: importing this package registers every built-in detector.

The paper's detector (``proposed``), the reconstructed comparison methods (``con1``,
``con2``, ``con3``) and the baselines (``mog2``, ``knn``, ``frame_difference``, ``mog``,
``gmg``, ``cnt``, ``gsoc``, ``lsbp``) and the motion-field detectors of spec §6
(``s1_block_motion``, ``s2_egomotion_mog``, ``s3_horn_schunck``) all share
:mod:`omnibench.detectors.frontend` and :mod:`omnibench.detectors.backend`.
"""

from omnibench.detectors import baselines, con1, con2, con3, proposed, s1_block_motion, s2_egomotion, s3_flow

__all__ = ["baselines", "con1", "con2", "con3", "proposed", "s1_block_motion", "s2_egomotion", "s3_flow"]
