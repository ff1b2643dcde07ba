"""Pinhole camera with a flat-ground calibration."""

import math

import cv2
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnibench.camera.perspective import PinholeCamera
from omnibench.camera.seam import Box
from omnibench.errors import OmnibenchError

CAMERA = PinholeCamera((320, 240), focal_px=300.0, height_m=6.0, tilt_deg=15.0)


def test_principal_ray_meets_the_ground_at_h_over_tan_tilt():
    assert CAMERA.distance_at(159.5, 119.5) == pytest.approx(6.0 / math.tan(math.radians(15.0)))


def test_rays_at_or_above_the_horizon_have_no_ground_point():
    horizon_v = 119.5 - 300.0 * math.tan(math.radians(15.0))  # horizon row of the image
    assert CAMERA.distance_at(159.5, horizon_v - 1.0) is None
    assert CAMERA.distance_at(159.5, horizon_v + 1.0) > 50.0
    x, z = CAMERA.pixel_to_ground(np.array([10.0, 10.0]), np.array([0.0, 200.0]))
    assert np.isnan(x[0]) and np.isfinite(z[1])


def test_parity_with_cv2_project_points():
    rng = np.random.default_rng(1)
    x, z = rng.uniform(-10, 10, 50), rng.uniform(5, 60, 50)
    # OpenCV's right-handed world: x right, y DOWN, z forward; the road is y = +h
    ground = np.stack([x, np.full(50, 6.0), z], axis=1)
    tau = math.radians(15.0)
    # rows: the OpenCV camera axes (right, down, forward) of a camera pitched down by tau
    rot = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(tau), -math.sin(tau)], [0.0, math.sin(tau), math.cos(tau)]])
    k = np.array([[300.0, 0.0, 159.5], [0.0, 300.0, 119.5], [0.0, 0.0, 1.0]])
    projected, _ = cv2.projectPoints(ground, cv2.Rodrigues(rot)[0], np.zeros(3), k, None)
    u, v = CAMERA.ground_to_pixel(x, z)
    np.testing.assert_allclose(np.stack([u, v], axis=1), projected[:, 0, :], atol=1e-6)


@given(st.floats(-20.0, 20.0), st.floats(2.0, 80.0))
def test_ground_pixel_ground_is_identity(x, z):
    u, v = CAMERA.ground_to_pixel(x, z)
    back = CAMERA.pixel_to_ground(u, v)
    assert back[0] == pytest.approx(x, abs=1e-6) and back[1] == pytest.approx(z, abs=1e-6)


def test_behind_the_camera_has_no_pixel():
    assert CAMERA.ground_to_pixel(0.0, -30.0) is None


def test_box_distance_from_the_bottom_centre_and_rescaling():
    u, v = CAMERA.ground_to_pixel(1.0, 20.0)
    box = Box(u + 0.5 - 4.0, v + 0.5 - 30.0, 8.0, 30.0)
    assert CAMERA.box_distance(box) == pytest.approx(math.hypot(1.0, 20.0))
    double = CAMERA.scaled_to((640, 480))
    assert double.focal_px == 600.0
    assert double.box_distance(box.scaled(2.0, 2.0)) == pytest.approx(math.hypot(1.0, 20.0), rel=1e-6)


def test_uncalibrated_camera_knows_no_distance():
    camera = PinholeCamera((320, 240), focal_px=300.0)
    assert not camera.calibrated
    assert camera.box_distance(Box(0, 200, 10, 20)) is None
    assert camera.pixel_to_ground(1.0, 2.0) is None and camera.ground_to_pixel(1.0, 2.0) is None
    assert camera.periodic_width is None


def test_bad_calibration():
    with pytest.raises(OmnibenchError):
        PinholeCamera((320, 240), focal_px=-1.0)
    with pytest.raises(OmnibenchError):
        PinholeCamera((320, 240), focal_px=300.0, height_m=5.0, tilt_deg=95.0)
