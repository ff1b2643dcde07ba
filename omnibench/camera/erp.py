"""Equirectangular (ERP) pixel <-> (longitude, latitude) <-> unit direction ([P] Sec. II-C, Eqs. 3-4; ``docs/reconstructions.md#lens-model``).

Conventions (``docs/internals.md``): camera frame ``x`` right, ``y`` up, ``z`` = front
optical axis; longitude ``λ ∈ [−π, π)`` with 0 straight ahead and ``+π/2`` to the
right (``+x``); latitude ``φ ∈ [−π/2, π/2]``, positive up. For an ERP image of size
``(W, H)``::

    u = (λ + π)/(2π)·W − 0.5        v = (π/2 − φ)/π·H − 0.5
    d = (cos φ sin λ,  sin φ,  cos φ cos λ)

so pixel ``(i, j)`` has its centre at ``(u, v) = (i, j)``. All functions are vectorised
over numpy arrays of any (broadcastable) shape.
"""

from __future__ import annotations

import math

import numpy as np

_TWO_PI = 2.0 * math.pi


def erp_to_lonlat(
    u: np.ndarray | float, v: np.ndarray | float, erp_size: tuple[int, int]
) -> tuple[np.ndarray, np.ndarray]:
    """Longitude and latitude (radians) of ERP pixel coordinates ``(u, v)`` (``docs/reconstructions.md#lens-model``).

    ``u`` is not wrapped: ``λ`` runs past ``±π`` for ``u`` outside ``[−0.5, W − 0.5)``.
    """
    width, height = erp_size
    lon = (np.asarray(u, dtype=np.float64) + 0.5) / width * _TWO_PI - math.pi
    lat = math.pi / 2.0 - (np.asarray(v, dtype=np.float64) + 0.5) / height * math.pi
    return lon, lat


def lonlat_to_erp(
    lon: np.ndarray | float, lat: np.ndarray | float, erp_size: tuple[int, int]
) -> tuple[np.ndarray, np.ndarray]:
    """ERP pixel coordinates ``(u, v)`` of longitude/latitude (radians) (``docs/reconstructions.md#lens-model``).

    Longitude is wrapped into ``[−π, π)``, so ``u ∈ [−0.5, W − 0.5)``.
    """
    width, height = erp_size
    lon_wrapped = np.mod(np.asarray(lon, dtype=np.float64) + math.pi, _TWO_PI)
    u = lon_wrapped / _TWO_PI * width - 0.5
    v = (math.pi / 2.0 - np.asarray(lat, dtype=np.float64)) / math.pi * height - 0.5
    return u, v


def lonlat_to_direction(lon: np.ndarray | float, lat: np.ndarray | float) -> np.ndarray:
    """Unit direction ``(cos φ sin λ, sin φ, cos φ cos λ)``, shape ``(..., 3)`` (``docs/reconstructions.md#lens-model``)."""
    lon = np.asarray(lon, dtype=np.float64)
    lat = np.asarray(lat, dtype=np.float64)
    cos_lat = np.cos(lat)
    return np.stack(np.broadcast_arrays(cos_lat * np.sin(lon), np.sin(lat), cos_lat * np.cos(lon)), axis=-1)


def direction_to_lonlat(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Longitude ``atan2(d_x, d_z)`` and latitude ``asin(d_y)`` of directions ``(..., 3)`` (``docs/reconstructions.md#lens-model``).

    Directions need not be unit length (they are normalised first); a zero vector
    gives a NaN latitude.
    """
    d = np.asarray(d, dtype=np.float64)
    norm = np.linalg.norm(d, axis=-1)
    lon = np.arctan2(d[..., 0], d[..., 2])
    with np.errstate(invalid="ignore", divide="ignore"):
        lat = np.arcsin(np.clip(d[..., 1] / norm, -1.0, 1.0))
    return lon, lat


def erp_to_direction(u: np.ndarray | float, v: np.ndarray | float, erp_size: tuple[int, int]) -> np.ndarray:
    """Unit camera-frame direction of ERP pixel coordinates, shape ``(..., 3)`` float64."""
    return lonlat_to_direction(*erp_to_lonlat(u, v, erp_size))


def direction_to_erp(d: np.ndarray, erp_size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """ERP pixel coordinates ``(u, v)`` of camera-frame directions ``(..., 3)``."""
    return lonlat_to_erp(*direction_to_lonlat(d), erp_size)
