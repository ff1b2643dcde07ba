"""Radial models of a single fisheye lens: image radius as a fraction of the image-circle radius (``docs/reconstructions.md#lens-model``).

A single fisheye lens (``docs/fisheye.md``) images a ray at angle ``θ`` from its optical axis at the
image radius ``r = R · g(θ) / g(θmax)``, where ``R`` is the pixel radius of the image
circle and ``θmax`` the half-angle that circle corresponds to. The normalised radius
``ρ = r / R`` is therefore 1 on the rim for every model. Models (config ``fisheye.model``),
with the textbook projection functions ``g``:

``equidistant``   ``g = θ``            (``r = f θ``)
``equisolid``     ``g = 2 sin(θ/2)``   (``r = 2 f sin(θ/2)``)
``stereographic`` ``g = 2 tan(θ/2)``   (``r = 2 f tan(θ/2)``)
``orthographic``  ``g = sin θ``        (``r = f sin θ``; ``θmax <= 90°``)
``table``         a measured ``(θ in degrees, r)`` table, linearly interpolated like the
                  THETA table of :mod:`omnibench.camera.lens`; its ``r`` may be in any unit
                  (it is divided by its value at ``θmax``).

All functions are vectorised over numpy arrays.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from omnibench.errors import OmnibenchError

FISHEYE_MODELS: tuple[str, ...] = ("equidistant", "equisolid", "stereographic", "orthographic", "table")

Table = tuple[tuple[float, float], ...]


def _g(theta: np.ndarray, model: str) -> np.ndarray:
    if model == "equidistant":
        return theta
    if model == "equisolid":
        return 2.0 * np.sin(theta / 2.0)
    if model == "stereographic":
        return 2.0 * np.tan(theta / 2.0)
    return np.sin(theta)  # orthographic


def _g_inverse(value: np.ndarray, model: str) -> np.ndarray:
    if model == "equidistant":
        return value
    if model == "equisolid":
        return 2.0 * np.arcsin(np.clip(value / 2.0, 0.0, 1.0))
    if model == "stereographic":
        return 2.0 * np.arctan(value / 2.0)
    return np.arcsin(np.clip(value, 0.0, 1.0))  # orthographic


def _table_arrays(table: Table, theta_max: float) -> tuple[np.ndarray, np.ndarray]:
    theta = np.deg2rad(np.asarray([row[0] for row in table], dtype=np.float64))
    radius = np.asarray([row[1] for row in table], dtype=np.float64)
    return theta, radius / float(np.interp(theta_max, theta, radius))


def fisheye_radius(theta: np.ndarray | float, model: str, theta_max_deg: float, table: Table = ()) -> np.ndarray:
    """Normalised image radius ``ρ(θ) = g(θ)/g(θmax)`` (module docstring).

    Parameters
    ----------
    theta : array_like
        Angle from the optical axis, radians, ``>= 0``.
    model : str
        One of :data:`FISHEYE_MODELS`.
    theta_max_deg : float
        Half-angle of the image-circle rim, degrees.
    table : tuple of (float, float)
        ``(θ degrees, r)`` rows, ``table`` model only; angles past the table are clamped.

    Returns
    -------
    ndarray
        ``ρ`` (float64), same shape as ``theta``.
    """
    theta = np.asarray(theta, dtype=np.float64)
    theta_max = math.radians(theta_max_deg)
    if model == "table":
        t, rho = _table_arrays(table, theta_max)
        return np.interp(theta, t, rho)
    return _g(theta, model) / float(_g(np.float64(theta_max), model))


def fisheye_angle(rho: np.ndarray | float, model: str, theta_max_deg: float, table: Table = ()) -> np.ndarray:
    """Inverse of :func:`fisheye_radius`: angle from the axis (radians) of normalised radii ``rho``."""
    rho = np.asarray(rho, dtype=np.float64)
    theta_max = math.radians(theta_max_deg)
    if model == "table":
        t, r = _table_arrays(table, theta_max)
        return np.interp(rho, r, t)
    return _g_inverse(rho * float(_g(np.float64(theta_max), model)), model)


def check_fisheye_model(model: object, theta_max_deg: object, table: object, where: str) -> tuple[str, float, Table]:
    """Validate a lens description; return ``(model, theta_max_deg, table)`` as typed values.

    Raises
    ------
    OmnibenchError
        At ``where.<key>``: unknown model, ``θmax`` outside ``(0, 180)`` (``(0, 90]`` for
        ``orthographic``, ``(0, 180)`` exclusive for ``stereographic``), a table that is not
        a list of ``[θ, r]`` pairs starting at ``[0, 0]`` with strictly increasing angles and
        radii and covering ``θmax``, or a table given to another model.
    """
    if model not in FISHEYE_MODELS:
        raise OmnibenchError(f"{where}.model", f"unknown fisheye lens model {model!r}; expected one of "
                             f"{', '.join(FISHEYE_MODELS)}")
    if isinstance(theta_max_deg, bool) or not isinstance(theta_max_deg, int | float) or not 0 < theta_max_deg < 180:
        raise OmnibenchError(f"{where}.theta_max_deg", f"must be a number of degrees in (0, 180), got {theta_max_deg!r}")
    if model == "orthographic" and theta_max_deg > 90:
        raise OmnibenchError(f"{where}.theta_max_deg", f"an orthographic lens images at most 90 degrees off axis, "
                             f"got {theta_max_deg}")
    if model != "table":
        if table:
            raise OmnibenchError(f"{where}.table", f"only the 'table' model takes a table, not {model!r}")
        return str(model), float(theta_max_deg), ()
    rows = _table_rows(table, f"{where}.table")
    if rows[-1][0] < theta_max_deg:
        raise OmnibenchError(f"{where}.table", f"the table ends at {rows[-1][0]:g} degrees, before theta_max_deg "
                             f"{theta_max_deg:g}")
    return "table", float(theta_max_deg), rows


def _table_rows(table: object, where: str) -> Table:
    if not isinstance(table, Sequence) or isinstance(table, str) or len(table) < 2:
        raise OmnibenchError(where, "must be a list of at least two [theta_deg, radius] pairs")
    rows = []
    for i, row in enumerate(table):
        if (not isinstance(row, Sequence) or isinstance(row, str) or len(row) != 2
                or not all(isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in row)):
            raise OmnibenchError(f"{where}[{i}]", f"must be a [theta_deg, radius] pair of numbers, got {row!r}")
        rows.append((float(row[0]), float(row[1])))
    if rows[0] != (0.0, 0.0):
        raise OmnibenchError(f"{where}[0]", f"the table must start at [0, 0], got {list(rows[0])}")
    for i in range(1, len(rows)):
        if rows[i][0] <= rows[i - 1][0] or rows[i][1] <= rows[i - 1][1]:
            raise OmnibenchError(f"{where}[{i}]", "angles and radii must both increase strictly")
    return tuple(rows)
