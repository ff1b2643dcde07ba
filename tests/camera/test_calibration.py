"""Dual-fisheye calibration: default THETA layout, data block round trip, validation."""

import math

import numpy as np
import pytest

from omnibench.camera.calibration import DualFisheyeCalibration, LensCalibration
from omnibench.errors import OmnibenchError


def test_default_layout_2to1():
    calib = DualFisheyeCalibration.default((1280, 640))
    assert (calib.front.cx, calib.front.cy) == (320.0, 320.0)
    assert (calib.rear.cx, calib.rear.cy) == (960.0, 320.0)
    assert calib.front.r90 == pytest.approx(0.884 * 320)
    assert calib.front.model == "theta_table" and calib.front_side == "left"
    # 0.884 W/4 · ρ(100°) = 0.945 W/4 (``docs/reconstructions.md#lens-model``): the circle fits in its half
    assert calib.front.max_radius_px == pytest.approx(0.945 * 320, rel=1e-3)


def test_default_theta_s_stream_and_front_side():
    calib = DualFisheyeCalibration.default((1280, 720), front_side="right")
    assert (calib.front.cx, calib.front.cy) == (960.0, 320.0)  # (3W/4, W/4) as in the SRC stream layout
    assert calib.rear.cx == 320.0
    with pytest.raises(OmnibenchError):
        DualFisheyeCalibration.default((1280, 640), front_side="top")


def test_mapping_round_trip():
    calib = DualFisheyeCalibration(
        LensCalibration("kannala_brandt", 321.5, 318.0, 280.0, roll_deg=1.5, k=(0.01, -0.02, 0.007, -0.001)),
        LensCalibration("kannala_brandt", 958.0, 322.0, 284.0, roll_deg=-0.5, k=(0.01, -0.02, 0.007, -0.001)),
        (1280, 640),
        "left",
    )
    again = DualFisheyeCalibration.from_mapping(calib.to_mapping())
    assert again == calib
    assert hash(again) == hash(calib)


def test_partial_block_takes_defaults_and_rescales():
    block = {"frame_size": [1280, 640], "front": {"r90": 290.0}}
    calib = DualFisheyeCalibration.from_mapping(block, frame_size=(1920, 960))
    assert calib.frame_size == (1920, 960)
    assert calib.front.r90 == pytest.approx(290.0 * 1.5)
    assert calib.front.cx == pytest.approx(480.0) and calib.rear.cx == pytest.approx(1440.0)
    assert DualFisheyeCalibration.from_mapping(None, (1280, 640)) == DualFisheyeCalibration.default((1280, 640))


def test_radius_and_angle_are_inverse():
    lens = DualFisheyeCalibration.default((1280, 640)).front
    theta = np.linspace(0, math.radians(100), 50)
    np.testing.assert_allclose(lens.angle_of_radius(lens.radius_px(theta)), theta, atol=1e-9)
    assert lens.radius_px(math.pi / 2) == pytest.approx(lens.r90)


@pytest.mark.parametrize(
    ("block", "where"),
    [
        ({"frame_size": [1280, 640], "front": {"r90": -3}}, "camera.lens.front.r90"),
        ({"frame_size": [1280, 640], "front": {"cx": "a"}}, "camera.lens.front.cx"),
        ({"frame_size": [1280, 640], "front": {"focal": 1}}, "camera.lens.front.focal"),
        ({"frame_size": [1280, 640], "modle": "x"}, "camera.lens.modle"),
        ({"frame_size": [1280, 640], "model": "fisheye"}, "camera.lens.model"),
        ({"frame_size": [1280, 640], "model": "kannala_brandt", "k": [1, 2]}, "camera.lens.k"),
        ({"frame_size": [0, 640]}, "camera.lens.frame_size"),
        ({}, "camera.lens.frame_size"),
        ({"frame_size": [1280, 640], "front_side": "up"}, "camera.lens.front_side"),
        ([1, 2], "camera.lens"),
    ],
)
def test_bad_blocks_name_the_key(block, where):
    with pytest.raises(OmnibenchError) as info:
        DualFisheyeCalibration.from_mapping(block)
    assert info.value.where == where


def test_rescaling_to_another_aspect_ratio_is_refused():
    with pytest.raises(OmnibenchError, match="aspect ratio"):
        DualFisheyeCalibration.default((1280, 640)).scaled_to((1280, 720))
