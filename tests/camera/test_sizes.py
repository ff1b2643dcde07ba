"""Image-size validation shared by the camera models."""

import numpy as np
import pytest

from omnibench.camera.sizes import image_size
from omnibench.errors import OmnibenchError


def test_accepts_integral_pairs():
    assert image_size([1280, 640], "k") == (1280, 640)
    assert image_size((np.int64(320), 240.0), "k") == (320, 240)


@pytest.mark.parametrize("bad", [(0, 640), (1280,), (1280.5, 640), (True, 640), "1280x640", None, (1, 2, 3)])
def test_rejects_everything_else(bad):
    with pytest.raises(OmnibenchError) as info:
        image_size(bad, "camera.lens.frame_size")
    assert info.value.where == "camera.lens.frame_size"
