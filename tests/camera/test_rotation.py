"""Zenith / tilt rotation (``docs/reconstructions.md#stitching-and-zenith-correction``): conventions and the data block."""

import math

import numpy as np
import pytest

from omnibench.camera.rotation import rotation_from_key, rotation_from_mapping, rotation_key, zenith_rotation
from omnibench.errors import OmnibenchError


def test_pitch_down_puts_the_horizon_above_the_axis():
    rot = zenith_rotation(pitch_deg=10.0)
    d_cam = rot @ np.array([0.0, 0.0, 1.0])  # level straight ahead
    assert math.degrees(math.asin(d_cam[1])) == pytest.approx(10.0)
    # the optical axis itself points 10° below the horizon
    axis_level = rot.T @ np.array([0.0, 0.0, 1.0])
    assert math.degrees(math.asin(axis_level[1])) == pytest.approx(-10.0)


def test_roll_and_yaw_conventions():
    right_level = zenith_rotation(roll_deg=5.0).T @ np.array([1.0, 0.0, 0.0])
    assert right_level[1] == pytest.approx(-math.sin(math.radians(5.0)))  # right side goes down
    axis_level = zenith_rotation(yaw_deg=30.0).T @ np.array([0.0, 0.0, 1.0])
    assert math.degrees(math.atan2(axis_level[0], axis_level[2])) == pytest.approx(30.0)


def test_rotation_is_proper_and_keys_round_trip():
    rot = zenith_rotation(3.0, -2.0, 40.0)
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(rot) == pytest.approx(1.0)
    np.testing.assert_allclose(rotation_from_key(rotation_key(rot)), rot, atol=1e-12)
    assert rotation_key(np.eye(3)) is None and rotation_key(None) is None
    with pytest.raises(OmnibenchError):
        rotation_key(np.diag([1.0, 1.0, -1.0]))


def test_mapping():
    assert rotation_from_mapping(None) is None
    assert rotation_from_mapping({"pitch_deg": 0}) is None
    np.testing.assert_allclose(
        rotation_from_mapping({"pitch_deg": 2.0, "yaw_deg": 1.0}), zenith_rotation(2.0, 0.0, 1.0)
    )
    with pytest.raises(OmnibenchError) as info:
        rotation_from_mapping({"tilt": 1.0})
    assert info.value.where == "camera.zenith.tilt"
    with pytest.raises(OmnibenchError):
        rotation_from_mapping({"pitch_deg": "x"})
