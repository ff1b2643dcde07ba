"""Pinhole camera with an optional flat-ground calibration, for ordinary clips (CDnet and the like).

A pinhole model with the principal point at the image
centre and square pixels. Its ground calibration is the camera height ``h`` above a
flat road, the downward tilt ``τ`` of the optical axis and the focal length ``f`` in
pixels (RECON: roll 0; the flat-ground model of ``docs/reconstructions.md#ground-distance`` carried over to a pinhole).
Without all three the camera is uncalibrated and every distance is None — never a
guess.

Geometry (camera ``x`` right, ``y`` up, ``z`` forward, as for the ERP camera frame):
pixel ``(u, v)`` (pixel ``(i, j)`` centred at ``(i, j)``) has the ray
``(a, b, 1)`` with ``a = (u + 0.5 − W/2)/f`` and ``b = (H/2 − v − 0.5)/f``. In the level frame (``y`` up, ``Z`` forward on the ground)
the ray is ``(a, b cos τ − sin τ, b sin τ + cos τ)``; it meets the ground ``y = −h``
iff its vertical component is negative, at ``X = a·t``, ``Z = (b sin τ + cos τ)·t`` with
``t = h / (sin τ − b cos τ)``. The ground distance is ``hypot(X, Z)``.
"""

from __future__ import annotations

import math

import numpy as np

from omnibench.camera.seam import Box
from omnibench.camera.sizes import image_size
from omnibench.errors import OmnibenchError


def _positive(value: float | None, where: str) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not (math.isfinite(value) and value > 0):
        raise OmnibenchError(where, f"must be a positive number, got {value!r}")
    return float(value)


class PinholeCamera:
    """Pinhole camera, optionally calibrated to a flat ground plane.

    Parameters
    ----------
    frame_size : tuple of int
        ``(W, H)`` of the images the pixel coordinates refer to.
    focal_px : float, optional
        Focal length in pixels at ``frame_size``.
    height_m : float, optional
        Camera height above the road, metres.
    tilt_deg : float, optional
        Downward tilt of the optical axis below the horizon, degrees, in ``(−90, 90)``.
    """

    def __init__(
        self,
        frame_size: tuple[int, int],
        focal_px: float | None = None,
        height_m: float | None = None,
        tilt_deg: float | None = None,
    ) -> None:
        self.frame_size = image_size(frame_size, "frame_size")
        self.focal_px = _positive(focal_px, "camera.perspective.focal_px")
        self.height_m = _positive(height_m, "camera.height_m")
        if tilt_deg is not None and (
            isinstance(tilt_deg, bool) or not isinstance(tilt_deg, int | float) or not -90.0 < tilt_deg < 90.0
        ):
            raise OmnibenchError(
                "camera.perspective.tilt_deg", f"must be a number in (-90, 90) degrees, got {tilt_deg!r}"
            )
        self.tilt_deg = None if tilt_deg is None else float(tilt_deg)

    @property
    def periodic_width(self) -> None:
        """Perspective images do not wrap: seam helpers take ``width=None``."""
        return None

    @property
    def calibrated(self) -> bool:
        """True when focal length, height and tilt are all known."""
        return self.focal_px is not None and self.height_m is not None and self.tilt_deg is not None

    def scaled_to(self, frame_size: tuple[int, int]) -> PinholeCamera:
        """The same camera for images resized to ``frame_size`` (focal scales with the width)."""
        focal = None if self.focal_px is None else self.focal_px * frame_size[0] / self.frame_size[0]
        return PinholeCamera(frame_size, focal, self.height_m, self.tilt_deg)

    def pixel_to_ground(self, u: np.ndarray | float, v: np.ndarray | float):
        """Ground point ``(X, Z)`` (metres, ``Z`` forward) seen at pixel ``(u, v)``.

        Returns
        -------
        tuple or None
            Scalars: ``(X, Z)`` or None (uncalibrated, or the ray misses the ground).
            Arrays: ``(X, Z)`` arrays with NaN where the ray misses the ground.
        """
        scalar = np.ndim(u) == 0 and np.ndim(v) == 0
        if not self.calibrated:
            if scalar:
                return None
            shape = np.broadcast(np.asarray(u), np.asarray(v)).shape
            return np.full(shape, np.nan), np.full(shape, np.nan)
        width, height = self.frame_size
        a = (np.asarray(u, dtype=np.float64) + 0.5 - width / 2.0) / self.focal_px
        b = (height / 2.0 - np.asarray(v, dtype=np.float64) - 0.5) / self.focal_px
        tau = math.radians(self.tilt_deg)
        down = math.sin(tau) - b * math.cos(tau)  # minus the vertical ray component
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(down > 0, self.height_m / np.where(down > 0, down, 1.0), np.nan)
        x, z = a * t, (b * math.sin(tau) + math.cos(tau)) * t
        if scalar:
            return None if math.isnan(float(x)) else (float(x), float(z))
        return x, z

    def ground_to_pixel(self, x: np.ndarray | float, z: np.ndarray | float):
        """Pixel ``(u, v)`` of ground point ``(X, Z)``; None/NaN when uncalibrated or behind the camera."""
        scalar = np.ndim(x) == 0 and np.ndim(z) == 0
        if not self.calibrated:
            return None if scalar else (np.full(np.shape(x), np.nan), np.full(np.shape(x), np.nan))
        width, height = self.frame_size
        tau = math.radians(self.tilt_deg)
        px = np.asarray(x, dtype=np.float64)
        py = np.full(np.broadcast(px, np.asarray(z)).shape, -self.height_m)
        pz = np.asarray(z, dtype=np.float64)
        depth = py * -math.sin(tau) + pz * math.cos(tau)  # along the optical axis
        up = py * math.cos(tau) + pz * math.sin(tau)
        with np.errstate(divide="ignore", invalid="ignore"):
            ok = depth > 0
            u = np.where(ok, width / 2.0 - 0.5 + self.focal_px * px / depth, np.nan)
            v = np.where(ok, height / 2.0 - 0.5 - self.focal_px * up / depth, np.nan)
        if scalar:
            return None if math.isnan(float(u)) else (float(u), float(v))
        return u, v

    def distance_at(self, u: float, v: float) -> float | None:
        """Horizontal ground distance (metres) of pixel ``(u, v)``, or None."""
        point = self.pixel_to_ground(u, v)
        return None if point is None else math.hypot(*point)

    def box_distance(self, box: Box) -> float | None:
        """Ground distance of a box's bottom centre (``docs/reconstructions.md#ground-distance``); None without a ground calibration."""
        u, bottom = box.bottom_centre
        return self.distance_at(u - 0.5, bottom - 0.5)
