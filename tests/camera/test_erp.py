"""ERP pixel <-> (longitude, latitude) <-> direction (``docs/reconstructions.md#lens-model``; docs/internals.md conventions)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnibench.camera.erp import (
    direction_to_erp,
    direction_to_lonlat,
    erp_to_direction,
    erp_to_lonlat,
    lonlat_to_direction,
    lonlat_to_erp,
)

SIZE = (1280, 640)


def test_known_directions():
    # image centre (between the four central pixels) = straight ahead, +z
    np.testing.assert_allclose(erp_to_direction(639.5, 319.5, SIZE), [0, 0, 1], atol=1e-12)
    # three quarters across = longitude +90° = camera right (+x)
    np.testing.assert_allclose(erp_to_direction(959.5, 319.5, SIZE), [1, 0, 0], atol=1e-12)
    # left edge = longitude -180° = straight back (-z)
    np.testing.assert_allclose(erp_to_direction(-0.5, 319.5, SIZE), [0, 0, -1], atol=1e-12)
    # top edge = zenith (+y)
    np.testing.assert_allclose(erp_to_direction(100.0, -0.5, SIZE), [0, 1, 0], atol=1e-12)


def test_pixel_formulas_of_internals():
    lon, lat = erp_to_lonlat(np.array([0.0, 1279.0]), np.array([0.0, 639.0]), SIZE)
    np.testing.assert_allclose(lon, [-math.pi + math.pi / 1280, math.pi - math.pi / 1280])
    np.testing.assert_allclose(lat, [math.pi / 2 - math.pi / 1280, -math.pi / 2 + math.pi / 1280])


def test_longitude_is_wrapped():
    u, _ = lonlat_to_erp(np.array([math.pi, -math.pi, 3 * math.pi + 0.1]), 0.0, SIZE)
    np.testing.assert_allclose(u, [-0.5, -0.5, lonlat_to_erp(-math.pi + 0.1, 0.0, SIZE)[0]])


@given(
    st.floats(-0.5, 1279.49, allow_nan=False),
    st.floats(0.0, 639.0, allow_nan=False),
)
def test_pixel_direction_round_trip(u, v):
    d = erp_to_direction(u, v, SIZE)
    assert np.linalg.norm(d) == pytest.approx(1.0)
    u2, v2 = direction_to_erp(d, SIZE)
    assert v2 == pytest.approx(v, abs=1e-7)
    if 1.0 < v < 638.0:  # longitude is meaningless at the poles
        assert (u2 - u + 640.0) % 1280.0 - 640.0 == pytest.approx(0.0, abs=1e-7)


@given(st.floats(-3.0, 3.0), st.floats(-1.5, 1.5))
def test_lonlat_direction_round_trip(lon, lat):
    lon2, lat2 = direction_to_lonlat(lonlat_to_direction(lon, lat) * 3.0)  # any length
    assert lat2 == pytest.approx(lat, abs=1e-9)
    assert lon2 == pytest.approx(lon, abs=1e-7)


def test_broadcasting_shapes():
    d = erp_to_direction(np.arange(8)[None, :], np.arange(4)[:, None], (8, 4))
    assert d.shape == (4, 8, 3)
    u, v = direction_to_erp(d, (8, 4))
    np.testing.assert_allclose(u, np.broadcast_to(np.arange(8), (4, 8)), atol=1e-9)
    np.testing.assert_allclose(v, np.broadcast_to(np.arange(4)[:, None], (4, 8)), atol=1e-9)
