"""Ground geometry of a level ERP (``docs/reconstructions.md#ground-distance``)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnibench.camera.ground import GroundGeometry
from omnibench.camera.seam import Box
from omnibench.errors import OmnibenchError

GEOMETRY = GroundGeometry(3.0, (1280, 640))


def test_row_of_atan_3_over_25_is_25_metres():
    beta = math.atan(3.0 / 25.0)
    v = (math.pi / 2 + beta) / math.pi * 640 - 0.5  # ``docs/reconstructions.md#ground-distance`` inverse
    assert GEOMETRY.distance_at_row(v) == pytest.approx(25.0, abs=0.01)
    assert GEOMETRY.row_of_distance(25.0) == pytest.approx(v)


@pytest.mark.parametrize("v", [0.0, 100.0, 319.0, 319.5])
def test_rows_at_or_above_the_horizon_have_no_distance(v):
    assert GEOMETRY.distance_at_row(v) is None
    assert GEOMETRY.pixel_to_ground(10.0, v) is None


def test_array_queries_use_inf_and_nan():
    d = GEOMETRY.distance_at_row(np.array([10.0, 319.5, 400.0]))
    assert math.isinf(d[0]) and math.isinf(d[1]) and math.isfinite(d[2])
    x, z = GEOMETRY.pixel_to_ground(np.array([5.0, 5.0]), np.array([10.0, 500.0]))
    assert np.isnan(x[0]) and np.isnan(z[0]) and np.isfinite(x[1])
    assert GEOMETRY.horizon_row == 319.5


@pytest.mark.parametrize(
    ("height", "column"),
    [
        (320, [0.11, 0.37, 0.81, 1.43, 2.26, 3.30]),
        (640, [0.06, 0.18, 0.39, 0.69, 1.08, 1.56]),
        (960, [0.04, 0.12, 0.26, 0.46, 0.71, 1.03]),
    ],
)
def test_sensitivity_table_of_spec(height, column):
    geometry = GroundGeometry(3.0, (2 * height, height))
    got = geometry.metres_per_pixel(np.array([5.0, 10.0, 15.0, 20.0, 25.0, 30.0]))
    np.testing.assert_allclose(got, column, atol=0.006)


def test_directions_on_the_ground():
    # straight ahead (longitude 0) is +Z, three quarters across is +X
    x, z = GEOMETRY.pixel_to_ground(639.5, GEOMETRY.row_of_distance(10.0))
    assert (x, z) == (pytest.approx(0.0, abs=1e-9), pytest.approx(10.0))
    x, z = GEOMETRY.pixel_to_ground(959.5, GEOMETRY.row_of_distance(10.0))
    assert (x, z) == (pytest.approx(10.0), pytest.approx(0.0, abs=1e-9))
    u, v = GEOMETRY.ground_to_pixel(0.0, 0.0)
    assert v == pytest.approx(639.5)  # the camera foot is the bottom edge


@given(
    st.floats(-60.0, 60.0, allow_nan=False),
    st.floats(-60.0, 60.0, allow_nan=False),
    st.floats(0.5, 20.0),
    st.sampled_from([(640, 320), (1280, 640), (1920, 960), (1280, 720)]),
)
def test_ground_pixel_ground_is_identity(x, z, height_m, size):
    if math.hypot(x, z) < 0.05:
        x = 0.05
    geometry = GroundGeometry(height_m, size)
    u, v = geometry.ground_to_pixel(x, z)
    assert -0.5 <= u < size[0] - 0.5 and geometry.horizon_row < v <= size[1] - 0.5
    back = geometry.pixel_to_ground(u, v)
    assert back is not None
    assert back[0] == pytest.approx(x, abs=1e-6) and back[1] == pytest.approx(z, abs=1e-6)


def test_array_ground_to_pixel_round_trip():
    rng = np.random.default_rng(3)
    x, z = rng.uniform(-40, 40, 100), rng.uniform(-40, 40, 100)
    back_x, back_z = GEOMETRY.pixel_to_ground(*GEOMETRY.ground_to_pixel(x, z))
    np.testing.assert_allclose(back_x, x, atol=1e-8)
    np.testing.assert_allclose(back_z, z, atol=1e-8)


def test_box_distance_uses_the_bottom_centre_not_the_centre():
    # a 1.7 m pedestrian standing 25 m away, straight ahead (``docs/reconstructions.md#ground-distance``)
    foot_edge = GEOMETRY.row_of_distance(25.0) + 0.5  # continuous edge coordinate of the ground contact
    head_beta = math.atan((3.0 - 1.7) / 25.0)
    head_edge = (math.pi / 2 + head_beta) / math.pi * 640
    box = Box(636.0, head_edge, 8.0, foot_edge - head_edge)
    assert GEOMETRY.box_distance(box) == pytest.approx(25.0, abs=1e-9)
    centre = GEOMETRY.distance_at_row(box.centre[1] - 0.5)
    assert centre == pytest.approx(34.9, abs=0.15)  # what [P]'s box centre would give
    x, z = GEOMETRY.box_ground_point(box)
    assert math.hypot(x, z) == pytest.approx(25.0) and z > 0
    assert GEOMETRY.box_distance(Box(0.0, 10.0, 5.0, 20.0)) is None


def test_range_rings_are_ordered():
    rows = GEOMETRY.range_ring_rows([5, 10, 15, 20, 25, 30])
    assert np.all(np.diff(rows) < 0) and np.all(rows > GEOMETRY.horizon_row)
    np.testing.assert_allclose(GEOMETRY.distance_at_row(rows), [5, 10, 15, 20, 25, 30])


def test_bad_input():
    with pytest.raises(OmnibenchError):
        GroundGeometry(0.0, (1280, 640))
    with pytest.raises(OmnibenchError):
        GroundGeometry(float("nan"), (1280, 640))
    with pytest.raises(OmnibenchError):
        GEOMETRY.metres_per_pixel(-1.0)
