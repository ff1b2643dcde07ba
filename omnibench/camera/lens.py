"""Radial lens models of a fisheye lens: normalised image radius ρ(θ) and its inverse (``docs/reconstructions.md#lens-model``).

Every model maps the angle θ between a ray and the optical axis (radians) to the
*normalised* image radius ``ρ = r / R90``, so that ``ρ(90°) = 1`` for every model; a
per-lens calibration supplies ``R90`` in pixels (:mod:`omnibench.camera.calibration`).
All functions take and return numpy arrays (any shape) or scalars.

Models (config ``lens.model``):

``theta_table`` (default)
    The Ricoh THETA V design distortion table, half-angle 0°..100° in 1° steps, image
    height in mm; "THETA S/SC/SC2 also use same lens unit"
    [SRC: ricohapi/theta-api-specs:theta-lens/README.md]. ``ρ`` is the table divided by
    its 90° value (1.9575 mm) and linearly interpolated (``np.interp``); the inverse
    interpolates the swapped table. Spec sample values: ρ(30°) = 0.3504,
    ρ(60°) = 0.6938, ρ(80°) = 0.9095, ρ(95°) = 1.0374, ρ(100°) = 1.0685.
``equidistant``
    ``ρ = θ / (π/2)``.
``kannala_brandt``
    ``r/f = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸)``, normalised by its 90° value; the
    default ``k`` is a least-squares fit to the Ricoh table (max error 0.004 mm).
    The inverse is solved by vectorised Newton iteration.
"""

from __future__ import annotations

import math

import numpy as np

from omnibench.errors import OmnibenchError

LENS_MODELS: tuple[str, ...] = ("theta_table", "equidistant", "kannala_brandt")

#: Ricoh THETA V (= S/SC/SC2) design image height in mm at half-angle 0°, 1°, ..., 100°
#: [SRC: ricohapi/theta-api-specs:theta-lens/README.md, "THETA V" distortion table].
# fmt: off
THETA_V_TABLE_MM: tuple[float, ...] = (
    0.0000, 0.0230, 0.0459, 0.0689, 0.0919, 0.1148, 0.1378, 0.1608, 0.1837, 0.2067,
    0.2296, 0.2526, 0.2755, 0.2984, 0.3213, 0.3442, 0.3671, 0.3900, 0.4129, 0.4357,
    0.4586, 0.4814, 0.5042, 0.5270, 0.5498, 0.5725, 0.5953, 0.6180, 0.6407, 0.6633,
    0.6860, 0.7086, 0.7312, 0.7538, 0.7764, 0.7990, 0.8215, 0.8440, 0.8665, 0.8890,
    0.9115, 0.9340, 0.9564, 0.9789, 1.0013, 1.0237, 1.0461, 1.0685, 1.0909, 1.1133,
    1.1357, 1.1580, 1.1804, 1.2027, 1.2250, 1.2473, 1.2695, 1.2917, 1.3139, 1.3361,
    1.3582, 1.3803, 1.4023, 1.4242, 1.4461, 1.4680, 1.4897, 1.5114, 1.5329, 1.5544,
    1.5758, 1.5970, 1.6181, 1.6390, 1.6598, 1.6804, 1.7009, 1.7211, 1.7411, 1.7609,
    1.7804, 1.7996, 1.8186, 1.8372, 1.8556, 1.8736, 1.8912, 1.9084, 1.9253, 1.9417,
    1.9575, 1.9733, 1.9884, 2.0030, 2.0172, 2.0308, 2.0440, 2.0566, 2.0688, 2.0804,
    2.0915,
)
# fmt: on
#: Focal length of the THETA V/S lens in mm [SRC: same table page].
THETA_V_FOCAL_MM = 1.30
#: Largest half-angle the table covers (degrees); also the default image-circle limit.
THETA_TABLE_MAX_DEG = 100.0
#: Kannala–Brandt coefficients: a least-squares fit to the THETA table (``docs/reconstructions.md#lens-model``).
THETA_KB_COEFFS: tuple[float, float, float, float] = (0.017177, -0.023408, 0.0079356, -0.0016148)

_TABLE_THETA = np.deg2rad(np.arange(len(THETA_V_TABLE_MM), dtype=np.float64))
_TABLE_RHO = np.asarray(THETA_V_TABLE_MM, dtype=np.float64) / THETA_V_TABLE_MM[90]
_HALF_PI = math.pi / 2.0


def _kb_polynomial(theta: np.ndarray, k: tuple[float, float, float, float]) -> np.ndarray:
    t2 = theta * theta
    return theta * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))))


def _kb_derivative(theta: np.ndarray, k: tuple[float, float, float, float]) -> np.ndarray:
    t2 = theta * theta
    return 1.0 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])))


def normalised_radius(
    theta: np.ndarray | float, model: str = "theta_table", k: tuple[float, float, float, float] = THETA_KB_COEFFS
) -> np.ndarray:
    """Normalised image radius ``ρ(θ) = r(θ) / r(90°)`` (``docs/reconstructions.md#lens-model``).

    Parameters
    ----------
    theta : array_like
        Angle from the optical axis in radians, ``>= 0``. For ``theta_table`` values past
        100° are clamped to ρ(100°); callers mask them with the image-circle limit.
    model : {"theta_table", "equidistant", "kannala_brandt"}
        Lens model.
    k : tuple of 4 float
        Kannala–Brandt ``k1..k4`` (used by ``kannala_brandt`` only).

    Returns
    -------
    ndarray
        ``ρ`` with the shape of ``theta`` (float64).
    """
    theta = np.asarray(theta, dtype=np.float64)
    if model == "theta_table":
        return np.interp(theta, _TABLE_THETA, _TABLE_RHO)
    if model == "equidistant":
        return theta / _HALF_PI
    if model == "kannala_brandt":
        return _kb_polynomial(theta, k) / float(_kb_polynomial(np.float64(_HALF_PI), k))
    raise OmnibenchError("lens.model", f"unknown lens model {model!r}; expected one of {', '.join(LENS_MODELS)}")


def angle_from_radius(
    rho: np.ndarray | float, model: str = "theta_table", k: tuple[float, float, float, float] = THETA_KB_COEFFS
) -> np.ndarray:
    """Inverse model ``θ(ρ)``: angle from the optical axis for a normalised radius (``docs/reconstructions.md#lens-model``).

    Parameters
    ----------
    rho : array_like
        Normalised radius ``r / R90``, ``>= 0``. For ``theta_table`` radii past ρ(100°)
        are clamped to 100°; callers mask them with the image-circle limit.
    model, k
        As in :func:`normalised_radius`.

    Returns
    -------
    ndarray
        θ in radians (float64), same shape as ``rho``.
    """
    rho = np.asarray(rho, dtype=np.float64)
    if model == "theta_table":
        return np.interp(rho, _TABLE_RHO, _TABLE_THETA)
    if model == "equidistant":
        return rho * _HALF_PI
    if model == "kannala_brandt":
        scale = float(_kb_polynomial(np.float64(_HALF_PI), k))
        target = rho * scale
        theta = rho * _HALF_PI
        for _ in range(12):  # Newton; the polynomial is monotone on the lens's field of view
            theta = theta - (_kb_polynomial(theta, k) - target) / _kb_derivative(theta, k)
        return theta
    raise OmnibenchError("lens.model", f"unknown lens model {model!r}; expected one of {', '.join(LENS_MODELS)}")


def check_model(model: str, k: tuple[float, float, float, float], theta_max_deg: float, where: str) -> None:
    """Raise :class:`OmnibenchError` unless ``model`` is known and monotone up to ``theta_max_deg``.

    Parameters
    ----------
    model, k
        As in :func:`normalised_radius`.
    theta_max_deg : float
        Image-circle limit (half-angle) the lens is used to, degrees.
    where : str
        Key path for the error message.
    """
    if model not in LENS_MODELS:
        raise OmnibenchError(
            f"{where}.model", f"unknown lens model {model!r}; expected one of {', '.join(LENS_MODELS)}"
        )
    if not 90.0 < theta_max_deg < 180.0:
        raise OmnibenchError(f"{where}.theta_max_deg", f"must lie in (90, 180) degrees, got {theta_max_deg}")
    if model == "theta_table" and theta_max_deg > THETA_TABLE_MAX_DEG:
        raise OmnibenchError(
            f"{where}.theta_max_deg", f"the THETA table ends at {THETA_TABLE_MAX_DEG:g} degrees, got {theta_max_deg}"
        )
    if model == "kannala_brandt":
        theta = np.linspace(0.0, math.radians(theta_max_deg), 512)
        if np.any(_kb_derivative(theta, k) <= 0):
            raise OmnibenchError(
                f"{where}.k", f"Kannala-Brandt coefficients {k} are not monotone up to {theta_max_deg} deg"
            )
