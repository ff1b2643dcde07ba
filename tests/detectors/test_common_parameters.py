"""The shared detector parameters: declared once on PipelineDetector, seen by the registry on every detector."""

from __future__ import annotations

import inspect

import pytest

from omnibench import registry
from omnibench.detectors.pipeline import PipelineDetector, with_common_parameters
from omnibench.errors import OmnibenchError

SHARED = [n for n in inspect.signature(PipelineDetector.__init__).parameters if n != "self"]
BUILT_IN = ["proposed", "con1", "con2", "con3", "mog2", "knn", "mog", "gmg", "cnt", "gsoc", "lsbp", "frame_difference",
            "s1_block_motion", "s2_egomotion_mog", "s3_horn_schunck"]


@pytest.mark.parametrize("name", BUILT_IN)
def test_every_detector_lists_the_shared_parameters_last_with_their_bounds(name):
    info = registry.detectors.get(name)
    names = [p.name for p in info.params]
    assert names[-len(SHARED):] == SHARED and len(set(names)) == len(names)
    assert registry.detectors.validate(name, {"gamma": 2.0, "morph_iterations": 2}) == {"gamma": 2.0,
                                                                                         "morph_iterations": 2}
    with pytest.raises(OmnibenchError, match="gamma"):
        registry.detectors.validate(name, {"gamma": 0})
    with pytest.raises(OmnibenchError, match="kernel_size"):
        registry.detectors.validate(name, {"kernel_size": 99})
    made = registry.detectors.create(name, {"kernel_size": 5, "min_contour_length": 3})
    assert made.back.kernel.shape == (5, 5) and made.back.min_contour_length == 3


def test_a_detector_that_does_not_pass_the_shared_parameters_on_is_refused():
    class Broken(PipelineDetector):
        def __init__(self, *, level: int = 1) -> None:
            super().__init__()

    Broken.__doc__ = "A detector without **common.\n\n    Parameters\n    ----------\n    level : int\n        A level.\n"
    with pytest.raises(TypeError, match=r"must take its own parameters and pass \*\*common on"):
        with_common_parameters(Broken)
