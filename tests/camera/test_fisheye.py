"""Single downward fisheye camera: lens models, flat-ground distance, contact point, re-projection (``docs/fisheye.md``)."""

import math

import cv2
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnibench.camera.fisheye import FisheyeCamera, FisheyeConverter
from omnibench.camera.fisheye_lens import FISHEYE_MODELS, fisheye_angle, fisheye_radius
from omnibench.camera.ground import GroundGeometry
from omnibench.camera.perspective import PinholeCamera
from omnibench.camera.seam import Box
from omnibench.errors import OmnibenchError

TABLE = ((0.0, 0.0), (30.0, 0.55), (60.0, 1.05), (90.0, 1.45), (100.0, 1.55))
DOWN = FisheyeCamera((960, 960), 479.5, 479.5, 480.0, height_m=6.0)


@pytest.mark.parametrize(("model", "g"), [
    ("equidistant", lambda t: t), ("equisolid", lambda t: 2 * math.sin(t / 2)),
    ("stereographic", lambda t: 2 * math.tan(t / 2)), ("orthographic", math.sin)])
def test_textbook_projection_functions(model, g):
    for theta in (0.1, 0.5, 1.0, 1.4):
        assert fisheye_radius(theta, model, 85.0) == pytest.approx(g(theta) / g(math.radians(85.0)), rel=1e-12)


@pytest.mark.parametrize("model", FISHEYE_MODELS)
def test_rim_is_one_and_the_inverse_round_trips(model):
    theta_max = 90.0 if model in ("orthographic", "table") else 100.0
    table = TABLE if model == "table" else ()
    assert fisheye_radius(math.radians(theta_max), model, theta_max, table) == pytest.approx(1.0)
    theta = np.linspace(0.0, math.radians(theta_max), 50)
    back = fisheye_angle(fisheye_radius(theta, model, theta_max, table), model, theta_max, table)
    np.testing.assert_allclose(back, theta, atol=1e-9)


def test_table_model_interpolates_the_table_over_its_rim_value():
    assert fisheye_radius(math.radians(45.0), "table", 90.0, TABLE) == pytest.approx(0.80 / 1.45)


def test_straight_down_distance_is_h_tan_theta():
    # equidistant, rim at 90 deg: r = 240 px is theta = 45 deg, so d = h tan 45 = h
    assert DOWN.distance_at(479.5 + 240.0, 479.5) == pytest.approx(6.0)
    assert DOWN.distance_at(479.5, 479.5 - 320.0) == pytest.approx(6.0 * math.tan(math.radians(60.0)))
    # image up is forward (+Z), image right is +X
    x, z = DOWN.pixel_to_ground(479.5, 479.5 - 240.0)
    assert (x, z) == pytest.approx((0.0, 6.0))
    assert DOWN.pixel_to_ground(479.5, 479.5) == pytest.approx((0.0, 0.0))


def test_rim_and_outside_the_circle_have_no_ground_point():
    assert DOWN.distance_at(479.5 + 480.0, 479.5) is None  # theta = 90: the horizon
    assert DOWN.distance_at(5.0, 5.0) is None  # outside the image circle
    assert FisheyeCamera((960, 960), 479.5, 479.5, 480.0).distance_at(600.0, 479.5) is None  # no height


def test_rendered_ground_rings_read_back_within_one_percent():
    # render 5 m range rings analytically (r = R * atan(d / h) / 90 deg, 1.5 px wide), then read every
    # ring pixel back through the camera model
    vs, us = np.mgrid[0:960, 0:960].astype(np.float64)
    radius = np.hypot(us - 479.5, vs - 479.5)
    for d in (2.0, 5.0, 10.0, 15.0, 20.0, 25.0):
        ring = np.abs(radius - 480.0 * math.atan(d / 6.0) / (math.pi / 2)) < 0.75
        x, z = DOWN.pixel_to_ground(us[ring], vs[ring])
        measured = np.hypot(x, z)
        assert ring.sum() > 100
        assert np.median(measured) == pytest.approx(d, rel=0.01)
        assert np.all(np.abs(measured / d - 1.0) < 0.02 + 0.75 * 6.0 / 480.0 * (1 + (d / 6.0) ** 2) / d * 1.6)


@pytest.mark.parametrize("tilt", [0.0, 30.0, 60.0, 85.0])
@given(x=st.floats(-20.0, 20.0), z=st.floats(1.0, 25.0))
def test_ground_pixel_ground_is_identity(tilt, x, z):
    camera = FisheyeCamera((1000, 800), 500.0, 400.0, 390.0, 100.0, "equisolid", height_m=4.0, tilt_deg=tilt,
                           roll_deg=7.0)
    pixel = camera.ground_to_pixel(x, z)
    if pixel is None:  # past the image circle
        return
    back = camera.pixel_to_ground(*pixel)
    assert back == pytest.approx((x, z), abs=1e-6)


def test_horizontal_fisheye_agrees_with_the_level_pinhole():
    # tilt 90 looks at the horizon: near the axis an equidistant fisheye and a pinhole of focal R/θmax agree
    camera = FisheyeCamera((640, 480), 319.5, 239.5, 300.0, 90.0, height_m=3.0, tilt_deg=90.0)
    pinhole = PinholeCamera((640, 480), 300.0 / (math.pi / 2), 3.0, 0.0)
    assert camera.distance_at(319.5, 239.5) is None  # the axis is the horizon
    assert camera.distance_at(319.5, 250.0) == pytest.approx(pinhole.distance_at(319.5, 250.0), rel=0.01)


def test_box_contact_point_is_where_the_radial_line_enters_the_box():
    nu, nv = DOWN.nadir_pixel
    assert (nu, nv) == pytest.approx((479.5, 479.5))
    # a box right of the centre, centred on the centre row: the contact point is on its left edge
    assert DOWN.box_contact_point(Box(600.0, 450.0, 20.0, 60.0)) == pytest.approx((599.5, 479.5))
    # a box up and right: the line from (480, 480) to its centre (620, 330) enters through the bottom edge v = 340
    assert DOWN.box_contact_point(Box(600.0, 320.0, 40.0, 20.0)) == pytest.approx((480 + 140 * 14 / 15 - 0.5, 339.5))
    # a box containing the nadir stands under the camera
    assert DOWN.box_distance(Box(470.0, 470.0, 20.0, 20.0)) == pytest.approx(0.0)
    # a tilted camera: the nadir lies at theta = tilt below the centre
    tilted = FisheyeCamera((960, 960), 479.5, 479.5, 480.0, height_m=6.0, tilt_deg=30.0)
    assert tilted.nadir_pixel == pytest.approx((479.5, 479.5 + 160.0))


def _rendered_box_errors(camera: FisheyeCamera, half_width: float) -> np.ndarray:
    """Relative error of box_distance for upright 1.7 m boxes at known ground positions inside 25 m."""
    rng = np.random.default_rng(3)
    errors = []
    for _ in range(300):
        d, bearing = rng.uniform(2.0, 25.0), rng.uniform(-math.pi, math.pi)
        x0, z0 = d * math.sin(bearing), d * math.cos(bearing)
        h = camera.height_m
        corners = np.array([[x0 + sx, y, z0 + sz] for sx in (-half_width, half_width)
                            for sz in (-half_width, half_width) for y in (-h, -h + 1.7)])
        u, v, imaged = camera.direction_to_pixel(corners / np.linalg.norm(corners, axis=1, keepdims=True))
        if imaged.all():
            box = Box(u.min() + 0.5, v.min() + 0.5, u.max() - u.min(), v.max() - v.min())
            errors.append(camera.box_distance(box) / d - 1.0)
    return np.asarray(errors)


def test_box_distance_of_rendered_upright_objects_inside_25_m():
    camera = FisheyeCamera((1280, 1280), 639.5, 639.5, 640.0, 95.0, "equisolid", height_m=8.0)
    thin = _rendered_box_errors(camera, 0.02)  # a pole: its image runs exactly along the radial line
    assert thin.size == 300 and np.abs(thin).max() < 0.02
    # a 0.5 x 0.5 m pedestrian: the contact point lies on its near side, never past its centre
    wide = _rendered_box_errors(camera, 0.25)
    assert wide.max() < 0.0 and abs(float(np.median(wide))) < 0.05 and wide.min() > -0.16


def test_scaling_keeps_the_ground_geometry():
    half = DOWN.scaled_to((480, 480))
    assert half.radius_px == 240.0 and half.cx == pytest.approx(239.5)
    assert half.distance_at(239.5 + 120.0, 239.5) == pytest.approx(6.0, rel=1e-6)
    with pytest.raises(OmnibenchError, match="aspect ratio"):
        DOWN.scaled_to((480, 240))


def test_mapping_round_trip_and_bad_values():
    camera = FisheyeCamera((800, 600), 401.0, 299.0, 290.0, 90.0, "table", TABLE, 5.0, 10.0, 2.0)
    assert FisheyeCamera.from_mapping(camera.to_mapping(), (800, 600), 5.0) == camera
    assert FisheyeCamera.from_mapping({}, (800, 600)).radius_px == 300.0
    with pytest.raises(OmnibenchError, match="unknown key"):
        FisheyeCamera.from_mapping({"fov": 180}, (800, 600))
    with pytest.raises(OmnibenchError) as exc:
        FisheyeCamera.from_mapping({"tilt_deg": 120}, (800, 600), where="clip.json camera.fisheye")
    assert exc.value.where == "clip.json camera.fisheye.tilt_deg"
    with pytest.raises(OmnibenchError, match="90 degrees"):
        FisheyeCamera.from_mapping({"model": "orthographic", "theta_max_deg": 95}, (800, 600))
    with pytest.raises(OmnibenchError, match="increase strictly"):
        FisheyeCamera.from_mapping({"model": "table", "table": [[0, 0], [50, 1], [40, 2], [90, 3]]}, (800, 600))
    with pytest.raises(OmnibenchError, match="ends at"):
        FisheyeCamera.from_mapping({"model": "table", "table": [[0, 0], [50, 1]]}, (800, 600))


def _dot_frame(camera: FisheyeCamera, points) -> np.ndarray:
    frame = np.zeros((camera.frame_size[1], camera.frame_size[0]), np.float32)
    for x, z in points:
        u, v = camera.ground_to_pixel(x, z)
        cv2.circle(frame, (round(u), round(v)), 3, 1.0, -1)
    return frame


def _centroid(image: np.ndarray, near: tuple[float, float], radius: int = 12) -> tuple[float, float]:
    u0, v0 = round(near[0]), round(near[1])
    patch = image[v0 - radius:v0 + radius + 1, u0 - radius:u0 + radius + 1]
    vs, us = np.mgrid[v0 - radius:v0 + radius + 1, u0 - radius:u0 + radius + 1]
    return float((patch * us).sum() / patch.sum()), float((patch * vs).sum() / patch.sum())


def test_fisheye_to_erp_puts_ground_points_where_the_erp_ground_model_says():
    points = [(0.0, 8.0), (6.0, 6.0), (-10.0, 3.0), (4.0, -12.0)]
    erp = FisheyeConverter(DOWN, (1280, 640)).convert(_dot_frame(DOWN, points))
    ground = GroundGeometry(6.0, (1280, 640))
    for x, z in points:
        expected = ground.ground_to_pixel(x, z)
        assert _centroid(erp, expected) == pytest.approx(expected, abs=1.0)
    assert erp[:300].max() == 0.0  # the sky: a downward lens does not image it


def test_fisheye_to_perspective_agrees_with_the_pinhole_model():
    points = [(0.0, 10.0), (3.0, 12.0), (-4.0, 8.0)]
    view = FisheyeConverter(DOWN, (640, 480), "perspective", focal_px=400.0, tilt_deg=35.0)
    image = view.convert(_dot_frame(DOWN, points))
    pinhole = PinholeCamera((640, 480), 400.0, 6.0, 35.0)
    for x, z in points:
        expected = pinhole.ground_to_pixel(x, z)
        assert _centroid(image, expected) == pytest.approx(expected, abs=1.0)


def test_converter_rejects_wrong_frames_and_views():
    with pytest.raises(OmnibenchError, match="fisheye frame is 10x10"):
        FisheyeConverter(DOWN, (64, 32)).convert(np.zeros((10, 10), np.uint8))
    with pytest.raises(OmnibenchError, match="'erp' or 'perspective'"):
        FisheyeConverter(DOWN, (64, 32), "cubemap")
