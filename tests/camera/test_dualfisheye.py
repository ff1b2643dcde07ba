"""Dual-fisheye <-> ERP resampling (``docs/reconstructions.md#lens-model``)."""

import math

import cv2
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnibench.camera.calibration import DualFisheyeCalibration, LensCalibration
from omnibench.camera.dualfisheye import (
    ErpConverter,
    direction_to_fisheye,
    direction_to_lens_pixel,
    erp_to_fisheye,
    fisheye_directions,
    fisheye_to_direction,
)
from omnibench.camera.erp import erp_to_direction, erp_to_lonlat
from omnibench.camera.rotation import zenith_rotation
from omnibench.errors import OmnibenchError

ERP = (1280, 640)
CALIB = DualFisheyeCalibration.default((1280, 640))


def textured_erp(size=ERP, channels=3, seed=7):
    """Deterministic texture: blurred noise plus oriented sinusoids, full 0..255 range."""
    width, height = size
    rng = np.random.default_rng(seed)
    noise = cv2.GaussianBlur(rng.random((height, width, channels)).astype(np.float32), (0, 0), 2.5)
    noise = noise.reshape(height, width, channels)
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    waves = np.sin(xx / 9.0 + yy / 13.0) + np.sin(yy / 7.0 - xx / 23.0)
    img = noise * 4.0 + waves[..., None]
    img = (img - img.min()) / (img.max() - img.min()) * 255.0
    return np.rint(img.squeeze()).astype(np.uint8)


def away_from_poles(size=ERP, max_lat_deg=60.0):
    _, lat = erp_to_lonlat(0.0, np.arange(size[1]), size)
    return np.abs(np.degrees(lat)) <= max_lat_deg


@pytest.mark.parametrize("channels", [1, 3])
def test_round_trip_erp_fisheye_erp(channels):
    erp = textured_erp(channels=channels)
    fisheye = erp_to_fisheye(erp, CALIB)
    assert fisheye.shape[:2] == (640, 1280) and fisheye.dtype == np.uint8
    back = ErpConverter(CALIB, ERP).convert(fisheye)
    rows = away_from_poles()
    mae = np.abs(back.astype(np.float64) - erp)[rows].mean()
    assert mae < 2.0, mae
    # the texture really has contrast: a shifted copy is far off
    assert np.abs(np.roll(erp, 3, axis=1).astype(np.float64) - erp)[rows].mean() > 5.0


def test_seam_direction_lands_on_both_circles_at_r90():
    alpha = np.linspace(-math.pi, math.pi, 37)
    seam = np.stack([np.cos(alpha), np.sin(alpha), np.zeros_like(alpha)], axis=-1)  # θ = 90° from both axes
    for lens, rear in CALIB.lenses():
        x, y, theta = direction_to_lens_pixel(seam, lens, rear)
        np.testing.assert_allclose(np.degrees(theta), 90.0, atol=1e-9)
        np.testing.assert_allclose(np.hypot(x - lens.cx, y - lens.cy), lens.r90, rtol=1e-12)
    # camera right (+x) is to the right of the front centre and to the left of the rear centre
    xf, _, _ = direction_to_lens_pixel(np.array([1.0, 0.0, 0.0]), CALIB.front, rear=False)
    xr, _, _ = direction_to_lens_pixel(np.array([1.0, 0.0, 0.0]), CALIB.rear, rear=True)
    assert xf == pytest.approx(CALIB.front.cx + CALIB.front.r90)
    assert xr == pytest.approx(CALIB.rear.cx - CALIB.rear.r90)


def test_converter_maps_put_the_seam_columns_on_the_r90_circle():
    map_x, map_y = cv2.convertMaps(*ErpConverter(CALIB, ERP).maps, cv2.CV_32FC1)
    rows = away_from_poles()
    # longitude ±90° lies between columns 959|960 and 319|320: each column reads the lens
    # it is nearer to, half an ERP pixel (0.14°, < 0.5 px radius) inside the 90° circle
    for column, inside, outside in ((959, CALIB.front, CALIB.rear), (960, CALIB.rear, CALIB.front)):
        for col, lens in ((column, inside), (column - 640, outside)):
            radius = np.hypot(map_x[rows, col] - lens.cx, map_y[rows, col] - lens.cy)
            np.testing.assert_allclose(radius, lens.r90, atol=0.5)
            assert np.all(radius < lens.r90)


def test_hard_seam_is_exactly_one_remap_with_the_cached_maps():
    frame = erp_to_fisheye(textured_erp(), CALIB)
    converter = ErpConverter(CALIB, ERP)
    bare = cv2.remap(frame, *converter.maps, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
    np.testing.assert_array_equal(converter.convert(frame), bare)
    assert converter.maps[0].dtype == np.int16 and converter.maps[0].shape == (640, 1280, 2)
    again = ErpConverter(DualFisheyeCalibration.default((1280, 640)), (1280, 640))
    assert again.maps[0] is converter.maps[0]  # module-level cache keyed by value
    assert ErpConverter(CALIB, (640, 320)).maps[0].shape == (320, 640, 2)


def two_tone_frame():
    frame = np.zeros((640, 1280), np.uint8)
    frame[:, :640] = 200  # front lens half
    frame[:, 640:] = 100  # rear lens half
    return frame


def test_hard_seam_splits_at_90_degrees():
    erp = ErpConverter(CALIB, ERP).convert(two_tone_frame())
    lon, _ = erp_to_lonlat(np.arange(1280), 0.0, ERP)
    equator = erp[319]
    assert np.all(equator[np.abs(lon) < math.radians(89.5)] == 200)
    assert np.all(equator[np.abs(lon) > math.radians(90.5)] == 100)


def test_feathered_seam_is_a_linear_ramp():
    beta = 10.0
    erp = ErpConverter(CALIB, ERP, blend_deg=beta).convert(two_tone_frame()).astype(np.float64)
    lon, _ = erp_to_lonlat(np.arange(1280), 0.0, ERP)
    theta_f = np.abs(lon)  # on the equator the angle from the front axis is |λ|
    expected = 100.0 + 100.0 * np.clip(0.5 + (math.pi - 2.0 * theta_f) / (2.0 * math.radians(beta)), 0.0, 1.0)
    np.testing.assert_allclose(erp[319], expected, atol=1.01)
    assert len(np.unique(erp[319])) > 10  # really a ramp, not a step
    colour = ErpConverter(CALIB, ERP, blend_deg=beta).convert(np.dstack([two_tone_frame()] * 3))
    np.testing.assert_array_equal(colour, np.dstack([erp.astype(np.uint8)] * 3))
    # outside the band the feathered image equals the hard seam exactly
    frame = erp_to_fisheye(textured_erp(), CALIB)
    hard = ErpConverter(CALIB, ERP).convert(frame)
    soft = ErpConverter(CALIB, ERP, blend_deg=beta).convert(frame)
    far = np.abs(np.abs(lon) - math.pi / 2) > math.radians(beta)
    np.testing.assert_array_equal(soft[319:320, far], hard[319:320, far])


def test_yaw_rotation_is_a_column_shift():
    shift = 32  # 9° at W = 1280
    frame = erp_to_fisheye(textured_erp(), CALIB)
    level = ErpConverter(CALIB, ERP).convert(frame).astype(np.float64)
    turned = ErpConverter(CALIB, ERP, rotation=zenith_rotation(yaw_deg=shift * 360.0 / 1280)).convert(frame)
    assert np.abs(turned - np.roll(level, shift, axis=1)).mean() < 0.1


def test_tilted_camera_round_trip_is_level_again():
    rotation = zenith_rotation(pitch_deg=4.0, roll_deg=-3.0, yaw_deg=20.0)
    erp = textured_erp()
    tilted_frame = erp_to_fisheye(erp, CALIB, rotation=rotation)
    level = ErpConverter(CALIB, ERP, rotation=rotation).convert(tilted_frame)
    rows = away_from_poles()
    assert np.abs(level.astype(np.float64) - erp)[rows].mean() < 2.0
    unlevelled = ErpConverter(CALIB, ERP).convert(tilted_frame)
    assert np.abs(unlevelled.astype(np.float64) - erp)[rows].mean() > 10.0


def test_fisheye_directions_are_unit_rays_inside_the_circles():
    dirs, valid = fisheye_directions(CALIB)
    assert dirs.shape == (640, 1280, 3) and dirs.dtype == np.float32 and valid.shape == (640, 1280)
    assert fisheye_directions(CALIB)[0] is dirs  # cached
    assert not dirs.flags.writeable
    np.testing.assert_allclose(np.linalg.norm(dirs[valid], axis=-1), 1.0, atol=1e-5)
    assert np.all(dirs[~valid] == 0)
    # valid area = two discs of the 100° radius
    expected = 2 * math.pi * CALIB.front.max_radius_px**2
    assert valid.sum() == pytest.approx(expected, rel=0.005)
    assert not valid[0, 0] and not valid[320, 640]
    # the circle centres look along +z (front) and -z (rear)
    np.testing.assert_allclose(dirs[320, 320], [0, 0, 1], atol=1e-6)
    np.testing.assert_allclose(dirs[320, 960], [0, 0, -1], atol=1e-6)


def test_fisheye_directions_invert_the_projection():
    dirs, valid = fisheye_directions(CALIB)
    ys, xs = np.nonzero(valid)
    ys, xs = ys[::97], xs[::97]
    for lens, rear in CALIB.lenses():
        mine = (xs >= 640) == rear
        x, y, theta = direction_to_lens_pixel(dirs[ys[mine], xs[mine]].astype(np.float64), lens, rear)
        np.testing.assert_allclose(x, xs[mine], atol=2e-3)
        np.testing.assert_allclose(y, ys[mine], atol=2e-3)
        assert np.degrees(theta).max() == pytest.approx(100.0, abs=0.5)  # rays reach the 100° rim
    # with the hard seam, a ray within 90° of a lens's axis is looked up in that lens
    d = dirs[ys, xs].astype(np.float64)
    x, y, rear = direction_to_fisheye(d, CALIB)
    inner = np.abs(d[:, 2]) > 1e-3
    assert np.array_equal(rear[inner], d[inner, 2] < 0)


def test_erp_to_fisheye_is_black_outside_the_circles():
    fisheye = erp_to_fisheye(np.full((640, 1280, 3), 255, np.uint8), CALIB)
    _, valid = fisheye_directions(CALIB)
    assert np.all(fisheye[~valid] == 0)
    assert np.all(fisheye[valid] == 255)


def test_directions_the_frame_does_not_hold_come_out_black():
    # a front circle pushed up so its top is cut off by the frame edge
    moved = LensCalibration("theta_table", 320.0, 200.0, CALIB.front.r90)
    calib = DualFisheyeCalibration(moved, CALIB.rear, (1280, 640))
    converter = ErpConverter(calib, ERP)
    erp = converter.convert(np.full((640, 1280), 255, np.uint8))
    _, map_y = cv2.convertMaps(*converter.maps, cv2.CV_32FC1)
    assert np.all(erp[map_y < -1.0] == 0)
    assert np.count_nonzero(erp == 0) > 1000
    assert np.all(erp[(map_y >= 0) & (erp == 0)] == 0) and erp.max() == 255


def test_direction_lookup_between_circles():
    d, valid = fisheye_to_direction(np.array([640.0, 320.0]), np.array([320.0, 320.0]), CALIB)
    assert valid.tolist() == [False, True]
    np.testing.assert_allclose(d[0], 0.0)
    erp_front = erp_to_direction(639.5, 319.5, ERP)
    np.testing.assert_allclose(d[1], erp_front, atol=1e-12)


def test_bad_input():
    converter = ErpConverter(CALIB, ERP)
    with pytest.raises(OmnibenchError, match="calibration is for 1280x640"):
        converter.convert(np.zeros((720, 1280, 3), np.uint8))
    with pytest.raises(OmnibenchError, match="blend_deg"):
        ErpConverter(CALIB, ERP, blend_deg=25.0)
    with pytest.raises(OmnibenchError, match="erp_size"):
        ErpConverter(CALIB, (0, 640))
    with pytest.raises(OmnibenchError, match="r90"):
        ErpConverter(DualFisheyeCalibration(LensCalibration("equidistant", 1, 1, -5.0), CALIB.rear, (1280, 640)), ERP)
    with pytest.raises(OmnibenchError, match="rotation"):
        ErpConverter(CALIB, ERP, rotation=np.ones((3, 3)))


@pytest.mark.data
def test_round_trip_on_a_real_360_frame(data_root):
    capture = cv2.VideoCapture(str(data_root / "mot360_demo" / "demo.mp4"))
    ok, frame = capture.read()
    capture.release()
    assert ok, "could not read the first frame of mot360_demo/demo.mp4"
    erp = cv2.resize(frame, ERP, interpolation=cv2.INTER_AREA)  # 1280x720 panorama -> 2:1
    back = ErpConverter(CALIB, ERP).convert(erp_to_fisheye(erp, CALIB))
    assert np.abs(back.astype(np.float64) - erp)[away_from_poles()].mean() < 2.0


def spec_forward_map(u, v, erp_size, calib):
    """The ``docs/reconstructions.md#lens-model`` pseudo-code, one pixel at a time with the math module (the reference)."""
    width, height = erp_size
    lon = ((u + 0.5) / width) * 2 * math.pi - math.pi
    lat = math.pi / 2 - ((v + 0.5) / height) * math.pi
    d = (math.cos(lat) * math.sin(lon), math.sin(lat), math.cos(lat) * math.cos(lon))
    theta_f = math.acos(d[2])
    theta_r = math.pi - theta_f
    if theta_f <= theta_r:
        lens, theta, psi = calib.front, theta_f, math.atan2(d[1], d[0]) + math.radians(calib.front.roll_deg)
    else:
        lens, theta, psi = calib.rear, theta_r, math.atan2(d[1], -d[0]) + math.radians(calib.rear.roll_deg)
    r = float(lens.radius_px(theta))
    return lens.cx + r * math.cos(psi), lens.cy - r * math.sin(psi)


@pytest.mark.parametrize("model", ["theta_table", "equidistant", "kannala_brandt"])
def test_maps_match_the_spec_pseudo_code(model):
    calib = DualFisheyeCalibration(
        LensCalibration(model, 330.0, 318.0, 280.0, roll_deg=2.0),
        LensCalibration(model, 955.0, 322.0, 285.0, roll_deg=-1.0),
        (1280, 640),
    )
    size = (96, 48)
    map_x, map_y = cv2.convertMaps(*ErpConverter(calib, size).maps, cv2.CV_32FC1)
    for v in range(size[1]):
        for u in range(size[0]):
            x, y = spec_forward_map(u, v, size, calib)
            assert map_x[v, u] == pytest.approx(x, abs=1 / 32 + 1e-3)
            assert map_y[v, u] == pytest.approx(y, abs=1 / 32 + 1e-3)


@given(
    st.floats(-math.pi, math.pi),
    st.floats(-1.5, 1.5),
    st.sampled_from(["theta_table", "equidistant", "kannala_brandt"]),
    st.floats(-30.0, 30.0),
)
def test_direction_fisheye_direction_round_trip(lon, lat, model, roll):
    calib = DualFisheyeCalibration(
        LensCalibration(model, 320.0, 320.0, 282.0, roll_deg=roll),
        LensCalibration(model, 960.0, 320.0, 282.0, roll_deg=-roll),
        (1280, 640),
    )
    d = np.array([math.cos(lat) * math.sin(lon), math.sin(lat), math.cos(lat) * math.cos(lon)])
    x, y, rear = direction_to_fisheye(d, calib)
    back, valid = fisheye_to_direction(x, y, calib)
    assert bool(valid) and bool(rear) == (d[2] < 0)
    np.testing.assert_allclose(back, d, atol=1e-7)
