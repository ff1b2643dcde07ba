"""Lens models (``docs/reconstructions.md#lens-model``): known table values, normalisation, inverse round trips."""

import math

import numpy as np
import pytest

from omnibench.camera.lens import (
    LENS_MODELS,
    THETA_KB_COEFFS,
    THETA_V_FOCAL_MM,
    THETA_V_TABLE_MM,
    angle_from_radius,
    check_model,
    normalised_radius,
)
from omnibench.errors import OmnibenchError


@pytest.mark.parametrize(
    ("deg", "rho"), [(30, 0.3504), (60, 0.6938), (80, 0.9095), (90, 1.0), (95, 1.0374), (100, 1.0685)]
)
def test_theta_table_matches_spec_samples(deg, rho):
    assert normalised_radius(math.radians(deg)) == pytest.approx(rho, abs=5e-5)


def test_theta_table_endpoints_in_mm():
    assert len(THETA_V_TABLE_MM) == 101
    assert THETA_V_TABLE_MM[90] == 1.9575 and THETA_V_TABLE_MM[100] == 2.0915
    assert np.all(np.diff(THETA_V_TABLE_MM) > 0)


@pytest.mark.parametrize(("deg", "ratio"), [(10, 1.012), (50, 1.001), (80, 0.981), (90, 0.959), (100, 0.922)])
def test_table_against_equidistant_ratios_of_spec(deg, ratio):
    theta = math.radians(deg)
    assert THETA_V_TABLE_MM[deg] / (THETA_V_FOCAL_MM * theta) == pytest.approx(ratio, abs=1e-3)


@pytest.mark.parametrize("model", LENS_MODELS)
def test_every_model_is_normalised_at_90_degrees(model):
    assert normalised_radius(math.pi / 2, model) == pytest.approx(1.0, abs=1e-12)
    assert normalised_radius(0.0, model) == 0.0


@pytest.mark.parametrize("model", LENS_MODELS)
def test_inverse_round_trip(model):
    theta = np.linspace(0.0, math.radians(100.0), 1001)
    rho = normalised_radius(theta, model)
    assert np.all(np.diff(rho) > 0)
    np.testing.assert_allclose(angle_from_radius(rho, model), theta, atol=1e-9)


def test_kannala_brandt_fit_within_spec_error_of_table():
    theta = np.deg2rad(np.arange(101))
    table = np.asarray(THETA_V_TABLE_MM)
    # r/f = θ(1 + k1θ² + ...) in mm: spec max error 0.004 mm
    k1, k2, k3, k4 = THETA_KB_COEFFS
    t2 = theta**2
    raw_mm = THETA_V_FOCAL_MM * theta * (1 + k1 * t2 + k2 * t2**2 + k3 * t2**3 + k4 * t2**4)
    assert np.max(np.abs(raw_mm - table)) < 0.00405
    # the model is the same polynomial normalised to ρ(90°) = 1
    np.testing.assert_allclose(
        normalised_radius(theta, "kannala_brandt", THETA_KB_COEFFS), raw_mm / raw_mm[90], rtol=1e-12
    )
    assert np.max(np.abs(raw_mm / raw_mm[90] - table / table[90])) < 0.003


def test_equidistant_is_linear():
    theta = np.array([0.1, 0.5, 1.2])
    np.testing.assert_allclose(normalised_radius(theta, "equidistant"), theta / (math.pi / 2))


def test_vectorised_shapes():
    theta = np.zeros((3, 4, 5))
    for model in LENS_MODELS:
        assert normalised_radius(theta, model).shape == (3, 4, 5)
        assert angle_from_radius(theta, model).shape == (3, 4, 5)


def test_bad_models_are_rejected():
    with pytest.raises(OmnibenchError, match="unknown lens model"):
        normalised_radius(0.5, "pinhole")
    with pytest.raises(OmnibenchError, match="THETA table ends"):
        check_model("theta_table", THETA_KB_COEFFS, 110.0, "lens")
    with pytest.raises(OmnibenchError, match="not monotone"):
        check_model("kannala_brandt", (0.0, 0.0, 0.0, -0.5), 100.0, "lens")
    check_model("kannala_brandt", THETA_KB_COEFFS, 100.0, "lens")
