"""Ground geometry of a level ERP image over a flat road (``docs/reconstructions.md#ground-distance``).

For camera height ``h`` (metres) and ERP size ``(W, H)``, the depression angle of row
``v`` below the horizon is ``β = ((v + 0.5)/H)·π − π/2``. Rows with ``β > 0`` meet the
ground at horizontal distance ``d = h / tan β`` from the foot of the camera pole, at the
ground point ``X = d sin λ``, ``Z = d cos λ`` (``docs/internals.md`` camera frame).
Rows at or above the horizon (``β <= 0``) never meet the ground: scalar queries return
``None`` and array queries ``inf`` (distances) or ``NaN`` (ground coordinates) — never a
made-up number.

Boxes are placed by their bottom centre (ground contact), not by the box centre that
[P] Sec. III-C uses for tracking: at h = 3 m the centre of a 1.7 m pedestrian at 25 m
reads 34.9 m (``docs/reconstructions.md#ground-distance``). A box ``(x, y, w, h)`` covers the pixel rows ``y .. y+h−1``
(edge convention of ``cv2.boundingRect`` and MOTChallenge), so its bottom edge lies at
the row coordinate ``v = y + h − 0.5`` of the pixel-centre convention used here.
"""

from __future__ import annotations

import math

import numpy as np

from omnibench.camera.erp import erp_to_lonlat, lonlat_to_erp
from omnibench.camera.seam import Box
from omnibench.camera.sizes import image_size
from omnibench.errors import OmnibenchError


class GroundGeometry:
    """Flat-ground model of a level ERP image (``docs/reconstructions.md#ground-distance``).

    Parameters
    ----------
    height_m : float
        Camera height above the road, metres (> 0).
    erp_size : tuple of int
        ``(W, H)`` of the ERP image the pixel coordinates refer to.
    """

    def __init__(self, height_m: float, erp_size: tuple[int, int]) -> None:
        if (
            isinstance(height_m, bool)
            or not isinstance(height_m, int | float)
            or not (math.isfinite(height_m) and height_m > 0)
        ):
            raise OmnibenchError("camera.height_m", f"must be a positive number of metres, got {height_m!r}")
        self.height_m = float(height_m)
        self.erp_size = image_size(erp_size, "erp_size")

    @property
    def periodic_width(self) -> float:
        """ERP width: the period of x (seam helpers take it as ``width``)."""
        return float(self.erp_size[0])

    @property
    def horizon_row(self) -> float:
        """Row coordinate of the horizon (``β = 0``): ``H/2 − 0.5``."""
        return self.erp_size[1] / 2.0 - 0.5

    def depression(self, v: np.ndarray | float) -> np.ndarray:
        """Depression angle ``β`` (radians, positive below the horizon) of row coordinates ``v``."""
        return -erp_to_lonlat(0.0, v, self.erp_size)[1]

    def distance_at_row(self, v: np.ndarray | float) -> float | None | np.ndarray:
        """Horizontal ground distance ``h / tan β`` of row ``v`` (``docs/reconstructions.md#ground-distance``).

        Returns
        -------
        float or None or ndarray
            For a scalar ``v``: metres, or None at/above the horizon. For an array:
            float64 metres with ``inf`` at/above the horizon.
        """
        d = self._distances(v)
        if np.ndim(v) == 0:
            value = float(d)
            return None if math.isinf(value) else value
        return d

    def _distances(self, v: np.ndarray | float) -> np.ndarray:
        """:meth:`distance_at_row` as an array, ``inf`` at/above the horizon."""
        beta = self.depression(v)
        return np.where(beta > 0, self.height_m / np.tan(np.where(beta > 0, beta, 1.0)), np.inf)

    def pixel_to_ground(self, u: np.ndarray | float, v: np.ndarray | float):
        """Ground point ``(X, Z)`` (metres) seen at ERP pixel ``(u, v)``.

        Returns
        -------
        tuple or None
            Scalars: ``(X, Z)`` floats, or None at/above the horizon. Arrays: ``(X, Z)``
            float64 arrays with NaN at/above the horizon.
        """
        lon, _ = erp_to_lonlat(u, v, self.erp_size)
        d = self._distances(v)
        d = np.where(np.isinf(d), np.nan, d)
        x, z = d * np.sin(lon), d * np.cos(lon)
        if np.ndim(u) == 0 and np.ndim(v) == 0:
            return None if math.isnan(float(x)) else (float(x), float(z))
        return x, z

    def ground_to_pixel(self, x: np.ndarray | float, z: np.ndarray | float):
        """ERP pixel ``(u, v)`` of ground point ``(X, Z)``: ``β = atan(h/d)``, ``λ = atan2(X, Z)``.

        ``u`` is wrapped into ``[−0.5, W − 0.5)``; the camera foot ``(0, 0)`` maps to the
        bottom of the image. Scalars in, floats out; arrays in, arrays out.
        """
        x_arr = np.asarray(x, dtype=np.float64)
        z_arr = np.asarray(z, dtype=np.float64)
        beta = np.arctan2(self.height_m, np.hypot(x_arr, z_arr))
        u, v = lonlat_to_erp(np.arctan2(x_arr, z_arr), -beta, self.erp_size)
        if np.ndim(x) == 0 and np.ndim(z) == 0:
            return float(u), float(v)
        return u, v

    def row_of_distance(self, distance_m: np.ndarray | float) -> np.ndarray:
        """Row coordinate ``v = (π/2 + atan(h/d))/π·H − 0.5`` of ground distance ``d`` (metres)."""
        d = np.asarray(distance_m, dtype=np.float64)
        beta = np.arctan2(self.height_m, d)
        return (math.pi / 2.0 + beta) / math.pi * self.erp_size[1] - 0.5

    def metres_per_pixel(self, distance_m: np.ndarray | float) -> float | np.ndarray:
        """Ground distance spanned by one pixel row towards the horizon at distance ``d``.

        ``d(row(d) − 1) − d``: how far off the distance is for one row of error (``docs/reconstructions.md#ground-distance``
        sensitivity table: h = 3 m, d = 25 m gives 2.26 m at H = 320 and 1.08 m at H = 640).
        ``inf`` when that row is already at or above the horizon.
        """
        d = np.asarray(distance_m, dtype=np.float64)
        if np.any(~(d > 0)):
            raise OmnibenchError("distance_m", "ground distances must be positive")
        out = self._distances(self.row_of_distance(d) - 1.0) - d
        return float(out) if out.ndim == 0 else out

    def range_ring_rows(self, distances) -> np.ndarray:
        """Row coordinates of range rings (e.g. every 5 m) for plots and distance bins."""
        return np.atleast_1d(self.row_of_distance(np.asarray(distances, dtype=np.float64)))

    def box_ground_point(self, box: Box) -> tuple[float, float] | None:
        """Ground point ``(X, Z)`` of a box's bottom centre, or None above the horizon."""
        u, bottom = box.bottom_centre
        return self.pixel_to_ground(u - 0.5, bottom - 0.5)

    def box_distance(self, box: Box) -> float | None:
        """Ground distance of a box from its bottom centre (``docs/reconstructions.md#ground-distance``), None above the horizon."""
        return self.distance_at_row(box.y + box.h - 0.5)
