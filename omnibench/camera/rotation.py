"""Zenith / tilt correction: the rotation from a level ERP frame to the camera frame (``docs/reconstructions.md#stitching-and-zenith-correction``).

Ground distance (``docs/reconstructions.md#ground-distance``) needs a *level* ERP (equator = horizon). When the camera
is tilted, directions of the level frame are rotated into the camera frame before the
lens projection, ``d_cam = R · d_level`` (``docs/reconstructions.md#stitching-and-zenith-correction``).

The camera's attitude is given by three angles (RECON convention, degrees):

* ``pitch_deg`` > 0: the front optical axis points below the horizon;
* ``roll_deg`` > 0: the camera is rolled clockwise about its front axis as seen from
  behind (its right side goes down);
* ``yaw_deg`` > 0: the front axis is turned to the right of the level frame's
  longitude 0.

The camera axes in level coordinates are ``C = Ry(yaw) · Rx(pitch) · Rz(−roll)`` and
``R = Cᵀ``. The frame ``x`` right, ``y`` up, ``z`` forward is left-handed, so these
matrices are not interchangeable with OpenCV's right-handed ``rvec``s without flipping
``y`` (``tests/camera/test_perspective.py`` shows the conversion). The data block ``ClipInfo.camera["zenith"]`` holds the three angles (see
:mod:`omnibench.clips.camera`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from omnibench.errors import OmnibenchError, unknown_key


def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def zenith_rotation(pitch_deg: float = 0.0, roll_deg: float = 0.0, yaw_deg: float = 0.0) -> np.ndarray:
    """Rotation ``R`` (3×3, float64) taking level-frame directions to camera-frame directions.

    Parameters
    ----------
    pitch_deg, roll_deg, yaw_deg : float
        Camera attitude in degrees (module docstring).

    Returns
    -------
    ndarray
        Orthonormal ``R`` with ``d_cam = R @ d_level``.
    """
    camera_axes = _rot_y(math.radians(yaw_deg)) @ _rot_x(math.radians(pitch_deg)) @ _rot_z(-math.radians(roll_deg))
    return camera_axes.T


def rotation_key(rotation: np.ndarray | None) -> tuple[float, ...] | None:
    """Hashable cache key of a rotation (None = identity), rounded to 1e-12."""
    if rotation is None:
        return None
    matrix = np.asarray(rotation, dtype=np.float64)
    if matrix.shape != (3, 3) or not np.all(np.isfinite(matrix)):
        raise OmnibenchError("rotation", f"must be a finite 3x3 matrix, got shape {matrix.shape}")
    if not np.allclose(matrix @ matrix.T, np.eye(3), atol=1e-6) or np.linalg.det(matrix) < 0:
        raise OmnibenchError("rotation", "must be a proper rotation (orthonormal, determinant +1)")
    if np.allclose(matrix, np.eye(3), atol=1e-12):
        return None
    return tuple(float(x) for x in np.round(matrix, 12).ravel())


def rotation_from_key(key: tuple[float, ...] | None) -> np.ndarray | None:
    """Inverse of :func:`rotation_key`."""
    return None if key is None else np.asarray(key, dtype=np.float64).reshape(3, 3)


def rotation_from_mapping(mapping: Mapping[str, Any] | None, where: str = "camera.zenith") -> np.ndarray | None:
    """Rotation of a ``{"pitch_deg", "roll_deg", "yaw_deg"}`` block (missing = 0; empty/None = no rotation)."""
    if not mapping:
        return None
    if not isinstance(mapping, Mapping):
        raise OmnibenchError(where, "must be a mapping of pitch_deg, roll_deg, yaw_deg")
    unknown = set(mapping) - {"pitch_deg", "roll_deg", "yaw_deg"}
    if unknown:
        raise OmnibenchError(f"{where}.{sorted(unknown)[0]}",
                             unknown_key(sorted(unknown)[0], ("pitch_deg", "roll_deg", "yaw_deg")))
    angles = {}
    for key in ("pitch_deg", "roll_deg", "yaw_deg"):
        value = mapping.get(key, 0.0)
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise OmnibenchError(f"{where}.{key}", f"must be a finite number of degrees, got {value!r}")
        angles[key] = float(value)
    if not any(angles.values()):
        return None
    return zenith_rotation(**angles)
