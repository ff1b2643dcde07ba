"""A single fisheye camera on a pole or a ceiling, with a flat-ground calibration (``docs/reconstructions.md#lens-model``; ``docs/fisheye.md``).

Intrinsics: the image-circle centre ``(cx, cy)`` (pixel ``(i, j)`` centred at ``(i, j)``),
its pixel radius ``R`` at the rim half-angle ``θmax``, a radial model
(:mod:`omnibench.camera.fisheye_lens`) and an in-plane roll ``ψ0``. A pixel at
``dx = u − cx``, ``dy = cy − v`` has ``r = hypot(dx, dy)``, ``ψ = atan2(dy, dx) − ψ0``,
``θ = θ(r/R)`` and the camera-frame ray ``c = (sin θ cos ψ, sin θ sin ψ, cos θ)`` (camera
``x`` right, ``y`` up in the image, ``z`` the optical axis).

Mounting: height ``h`` above a flat road and tilt ``τ`` of the optical axis, 0 = looking
straight down, 90 = looking at the horizon. With the pitch ``α = 90° − τ`` below the
horizon, the level frame of ``docs/internals.md`` (``x`` right, ``y`` up, ``Z`` forward
on the ground) sees the ray as ``(c_x, c_y cos α − c_z sin α, c_y sin α + c_z cos α)``
— the same rotation as :class:`~omnibench.camera.perspective.PinholeCamera` with tilt
``α``. For ``τ = 0`` the image's up direction points forward (``+Z``). A ray with a
negative vertical component ``d_y`` meets the ground ``y = −h`` at
``(X, Z) = (d_x, d_z)·h/(−d_y)``; its ground distance is ``hypot(X, Z)``, which for a
straight-down camera is ``h · tan θ``.

Ground contact of a box (RECON): every vertical line of the world images onto a curve
through the *nadir pixel* (the image of the straight-down ray: the image centre for
``τ = 0``, else the point at ``θ = τ`` below it), with the foot nearer the nadir than the
head, so an upright object's image runs radially away from the nadir. The contact point of
a box is where the line from the nadir pixel to the box centre enters the box — the foot of
an object seen along that radial line. (The box point nearest the nadir would be a corner
off the object for the slanted, axis-aligned boxes of a fisheye view.) A box containing the
nadir stands under the camera (distance 0). For ``τ = 90°`` the nadir lies straight below
the image centre and the rule gives a point of the bottom edge, near its centre, as the
bottom-centre rule of the ERP and pinhole cameras (``docs/reconstructions.md#ground-distance``).

Re-projection (``docs/reconstructions.md#lens-model``): :class:`FisheyeConverter` resamples fisheye frames into a
level ERP image or a virtual pinhole view with one bilinear remap of fixed-point maps (``cv2.remap``'s bytes),
built once per (camera, view) like the dual-fisheye converter's.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

import numpy as np

from omnibench.camera.bilinear import FixedPointRemap
from omnibench.camera.dualfisheye import OUTSIDE, fixed_point_maps
from omnibench.camera.erp import erp_to_direction
from omnibench.camera.fisheye_lens import Table, check_fisheye_model, fisheye_angle, fisheye_radius
from omnibench.camera.seam import Box
from omnibench.camera.sizes import image_size
from omnibench.errors import OmnibenchError, unknown_key

_KEYS = {"frame_size", "cx", "cy", "radius_px", "theta_max_deg", "model", "table", "tilt_deg", "roll_deg"}
_MAP_CACHE_SIZE = 4


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise OmnibenchError(where, f"must be a finite number, got {value!r}")
    return float(value)


@dataclass(frozen=True, slots=True)
class FisheyeCamera:
    """One fisheye lens, optionally calibrated to a flat ground plane (module docstring).

    Parameters
    ----------
    frame_size : tuple of int
        ``(W, H)`` of the frames the pixel coordinates refer to.
    cx, cy : float
        Image-circle centre, pixels.
    radius_px : float
        Pixel radius of the image circle (the rim, at ``theta_max_deg``).
    theta_max_deg : float
        Half-angle of the rim, degrees (90 = a 180° lens).
    model : str
        Radial model, :data:`~omnibench.camera.fisheye_lens.FISHEYE_MODELS`.
    table : tuple of (float, float)
        ``(θ degrees, r)`` rows of the ``table`` model.
    height_m : float or None
        Mounting height above the road, metres; None = no ground calibration.
    tilt_deg : float
        Tilt of the optical axis, 0 = straight down, 90 = horizontal, in ``[0, 90]``.
    roll_deg : float
        In-plane roll ``ψ0``, degrees.
    """

    frame_size: tuple[int, int]
    cx: float
    cy: float
    radius_px: float
    theta_max_deg: float = 90.0
    model: str = "equidistant"
    table: Table = ()
    height_m: float | None = None
    tilt_deg: float = 0.0
    roll_deg: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "frame_size", image_size(self.frame_size, "camera.fisheye.frame_size"))
        model, theta_max, table = check_fisheye_model(self.model, self.theta_max_deg, self.table, "camera.fisheye")
        object.__setattr__(self, "model", model)
        object.__setattr__(self, "theta_max_deg", theta_max)
        object.__setattr__(self, "table", table)
        for name in ("cx", "cy", "radius_px", "tilt_deg", "roll_deg"):
            object.__setattr__(self, name, _number(getattr(self, name), f"camera.fisheye.{name}"))
        if self.radius_px <= 0:
            raise OmnibenchError("camera.fisheye.radius_px", f"must be positive, got {self.radius_px}")
        if not 0.0 <= self.tilt_deg <= 90.0:
            raise OmnibenchError("camera.fisheye.tilt_deg", f"must lie in [0, 90] degrees (0 = straight down), "
                                 f"got {self.tilt_deg}")
        if self.height_m is not None:
            if not _number(self.height_m, "camera.height_m") > 0:
                raise OmnibenchError("camera.height_m", f"must be a positive number of metres, got {self.height_m!r}")
            object.__setattr__(self, "height_m", float(self.height_m))

    @classmethod
    def from_mapping(cls, block: Mapping[str, Any] | None, frame_size: tuple[int, int],
                     height_m: float | None = None, where: str = "camera.fisheye") -> FisheyeCamera:
        """Read a ``camera.fisheye`` block (keys of :meth:`to_mapping`; all optional).

        Defaults: the circle centred in the frame with radius ``min(W, H)/2``, equidistant,
        ``θmax = 90°``, tilt 0, roll 0. A block with its own ``frame_size`` is rescaled to
        ``frame_size``.

        Raises
        ------
        OmnibenchError
            At ``where.<key>`` for an unknown key or an impossible value.
        """
        if block is not None and not isinstance(block, Mapping):
            raise OmnibenchError(where, f"must be a mapping, got {type(block).__name__}")
        block = dict(block or {})
        unknown = set(block) - _KEYS
        if unknown:
            raise OmnibenchError(f"{where}.{sorted(unknown)[0]}", unknown_key(sorted(unknown)[0], _KEYS))
        own = image_size(block.get("frame_size", frame_size), f"{where}.frame_size")
        try:
            camera = cls(
                own, block.get("cx", own[0] / 2.0 - 0.5), block.get("cy", own[1] / 2.0 - 0.5),
                block.get("radius_px", min(own) / 2.0), block.get("theta_max_deg", 90.0),
                block.get("model", "equidistant"), block.get("table", ()), height_m,
                block.get("tilt_deg", 0.0), block.get("roll_deg", 0.0)).scaled_to(frame_size)
        except OmnibenchError as exc:
            raise OmnibenchError(exc.where.replace("camera.fisheye", where, 1), exc.what) from None
        return camera

    def to_mapping(self) -> dict[str, Any]:
        """The ``camera.fisheye`` block (round-trips with :meth:`from_mapping`; height is ``camera.height_m``)."""
        out: dict[str, Any] = {
            "frame_size": list(self.frame_size), "cx": self.cx, "cy": self.cy, "radius_px": self.radius_px,
            "theta_max_deg": self.theta_max_deg, "model": self.model, "tilt_deg": self.tilt_deg,
            "roll_deg": self.roll_deg,
        }
        if self.table:
            out["table"] = [list(row) for row in self.table]
        return out

    @property
    def periodic_width(self) -> None:
        """Fisheye images do not wrap: seam helpers take ``width=None``."""
        return None

    @property
    def calibrated(self) -> bool:
        """True when the mounting height is known (ground distances are defined)."""
        return self.height_m is not None

    def scaled_to(self, frame_size: tuple[int, int]) -> FisheyeCamera:
        """The same camera for frames resized to ``frame_size``.

        Raises
        ------
        OmnibenchError
            The aspect ratio changes by more than 0.5 % (the circle would become an ellipse).
        """
        width, height = image_size(frame_size, "frame_size")
        sx, sy = width / self.frame_size[0], height / self.frame_size[1]
        if abs(sx / sy - 1.0) > 0.005:
            raise OmnibenchError("camera.fisheye.frame_size", f"a fisheye calibration for {self.frame_size[0]}x"
                                 f"{self.frame_size[1]} cannot be rescaled to {width}x{height} (different aspect ratio)")
        if (width, height) == self.frame_size:
            return self
        return replace(self, frame_size=(width, height), cx=(self.cx + 0.5) * sx - 0.5,
                       cy=(self.cy + 0.5) * sy - 0.5, radius_px=self.radius_px * sx)

    # -- rays -------------------------------------------------------------------------------------------
    def _pitch(self) -> tuple[float, float]:
        alpha = math.radians(90.0 - self.tilt_deg)
        return math.cos(alpha), math.sin(alpha)

    def pixel_to_direction(self, u: np.ndarray | float, v: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Level-frame unit rays ``(..., 3)`` of pixels ``(u, v)`` and whether they lie inside the image circle."""
        dx = np.asarray(u, dtype=np.float64) - self.cx
        dy = self.cy - np.asarray(v, dtype=np.float64)
        r = np.hypot(dx, dy)
        psi = np.arctan2(dy, dx) - math.radians(self.roll_deg)
        theta = fisheye_angle(np.minimum(r / self.radius_px, 1.0), self.model, self.theta_max_deg, self.table)
        s = np.sin(theta)
        c = np.stack(np.broadcast_arrays(s * np.cos(psi), s * np.sin(psi), np.cos(theta)), axis=-1)
        cos_a, sin_a = self._pitch()
        d = np.stack((c[..., 0], c[..., 1] * cos_a - c[..., 2] * sin_a, c[..., 1] * sin_a + c[..., 2] * cos_a), axis=-1)
        return d, r <= self.radius_px

    def direction_to_pixel(self, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pixels ``(u, v)`` of level-frame directions ``(..., 3)`` and whether the lens images them (``θ <= θmax``)."""
        d = np.asarray(d, dtype=np.float64)
        cos_a, sin_a = self._pitch()
        c0 = d[..., 0]
        c1 = d[..., 1] * cos_a + d[..., 2] * sin_a
        c2 = -d[..., 1] * sin_a + d[..., 2] * cos_a
        theta = np.arctan2(np.hypot(c0, c1), c2)
        imaged = theta <= math.radians(self.theta_max_deg) + 1e-12
        r = self.radius_px * fisheye_radius(np.minimum(theta, math.radians(self.theta_max_deg)), self.model,
                                            self.theta_max_deg, self.table)
        psi = np.arctan2(c1, c0) + math.radians(self.roll_deg)
        return self.cx + r * np.cos(psi), self.cy - r * np.sin(psi), imaged

    # -- ground -----------------------------------------------------------------------------------------
    def pixel_to_ground(self, u: np.ndarray | float, v: np.ndarray | float):
        """Ground point ``(X, Z)`` (metres) seen at pixel ``(u, v)``.

        Returns
        -------
        tuple or None
            Scalars: ``(X, Z)``, or None when uncalibrated, outside the image circle or the
            ray misses the ground. Arrays: ``(X, Z)`` arrays with NaN there.
        """
        scalar = np.ndim(u) == 0 and np.ndim(v) == 0
        d, inside = self.pixel_to_direction(u, v)
        down = -d[..., 1]
        ok = inside & (down > 1e-12) & self.calibrated
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(ok, (self.height_m or 0.0) / np.where(ok, down, 1.0), np.nan)
        x, z = d[..., 0] * t, d[..., 2] * t
        if scalar:
            return None if math.isnan(float(x)) else (float(x), float(z))
        return x, z

    def ground_to_pixel(self, x: np.ndarray | float, z: np.ndarray | float):
        """Pixel ``(u, v)`` of ground point ``(X, Z)``; None/NaN when uncalibrated or outside the image circle."""
        scalar = np.ndim(x) == 0 and np.ndim(z) == 0
        px, pz = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(z, dtype=np.float64))
        d = np.stack((px, np.full(px.shape, -(self.height_m or 1.0)), pz), axis=-1)
        u, v, imaged = self.direction_to_pixel(d)
        ok = imaged & self.calibrated
        u, v = np.where(ok, u, np.nan), np.where(ok, v, np.nan)
        if scalar:
            return None if math.isnan(float(u)) else (float(u), float(v))
        return u, v

    def distance_at(self, u: float, v: float) -> float | None:
        """Horizontal ground distance (metres) of pixel ``(u, v)``, or None."""
        point = self.pixel_to_ground(u, v)
        return None if point is None else math.hypot(*point)

    @property
    def nadir_pixel(self) -> tuple[float, float]:
        """Pixel of the straight-down ray: the image centre for tilt 0, at ``θ = τ`` below it otherwise."""
        u, v, _ = self.direction_to_pixel(np.array([0.0, -1.0, 0.0]))
        return float(u), float(v)

    def box_contact_point(self, box: Box) -> tuple[float, float]:
        """Ground contact pixel of a box: where the nadir -> box-centre line enters the box (RECON, module docstring).

        Returns pixel-centre coordinates (pixel ``(i, j)`` centred at ``(i, j)``); the box covers
        the edge coordinates ``[x, x + w] × [y, y + h]``.
        """
        nadir = np.asarray(self.nadir_pixel) + 0.5  # edge coordinates, as the box
        lo, hi = np.array([box.x, box.y]), np.array([box.x + box.w, box.y + box.h])
        step = (lo + hi) / 2.0 - nadir
        entry = 0.0
        for a in range(2):
            if step[a] != 0.0:
                entry = max(entry, ((lo[a] if step[a] > 0 else hi[a]) - nadir[a]) / step[a])
        point = nadir + min(entry, 1.0) * step - 0.5
        return float(point[0]), float(point[1])

    def box_distance(self, box: Box) -> float | None:
        """Ground distance of a box's contact point; None without a ground calibration or off the ground."""
        return self.distance_at(*self.box_contact_point(box))


@lru_cache(maxsize=_MAP_CACHE_SIZE)
def _maps(camera: FisheyeCamera, view: tuple) -> tuple[np.ndarray, np.ndarray]:
    kind, (width, height) = view[0], view[1]
    if kind == "erp":
        d = erp_to_direction(np.arange(width)[None, :], np.arange(height)[:, None], (width, height))
    else:
        focal, tilt = view[2], math.radians(view[3])
        a = (np.arange(width)[None, :] + 0.5 - width / 2.0) / focal
        b = (height / 2.0 - np.arange(height)[:, None] - 0.5) / focal
        a, b = np.broadcast_arrays(a, b)
        ray = np.stack((a, b * math.cos(tilt) - math.sin(tilt), b * math.sin(tilt) + math.cos(tilt)), axis=-1)
        d = ray / np.linalg.norm(ray, axis=-1, keepdims=True)
    u, v, imaged = camera.direction_to_pixel(d)
    u, v = np.where(imaged, u, OUTSIDE), np.where(imaged, v, OUTSIDE)
    return fixed_point_maps(u, v)


@lru_cache(maxsize=_MAP_CACHE_SIZE)
def _remap(camera: FisheyeCamera, view: tuple) -> FixedPointRemap:
    """The view's ``cv2.remap`` (8-bit BGR frames through the compiled loop, the same bytes)."""
    return FixedPointRemap(*_maps(camera, view), (camera.frame_size[1], camera.frame_size[0]))


class FisheyeConverter:
    """Fisheye frame -> level ERP image or virtual pinhole view, maps built once (``docs/reconstructions.md#lens-model``; ``docs/fisheye.md``).

    Parameters
    ----------
    camera : FisheyeCamera
        The lens; frames given to :meth:`convert` must have its ``frame_size``.
    out_size : tuple of int
        ``(W, H)`` of the output.
    view : {"erp", "perspective"}
        Level equirectangular image (longitude 0 = the image's up direction at tilt 0,
        the camera's forward ``+Z``), or a pinhole view looking forward (``+Z``).
    focal_px, tilt_deg : float, optional
        Pinhole focal length (pixels at ``out_size``) and downward tilt below the horizon
        (``perspective`` only; the geometry of :class:`~omnibench.camera.perspective.PinholeCamera`).
    """

    def __init__(self, camera: FisheyeCamera, out_size: tuple[int, int], view: str = "erp",
                 focal_px: float | None = None, tilt_deg: float | None = None) -> None:
        size = image_size(out_size, "out_size")
        if view == "erp":
            key: tuple = ("erp", size)
        elif view == "perspective":
            focal = _number(focal_px, "focal_px")
            tilt = _number(tilt_deg, "tilt_deg")
            if focal <= 0 or not -90.0 < tilt < 90.0:
                raise OmnibenchError("focal_px", f"need focal_px > 0 and tilt_deg in (-90, 90), got {focal}, {tilt}")
            key = ("perspective", size, focal, tilt)
        else:
            raise OmnibenchError("view", f"must be 'erp' or 'perspective', got {view!r}")
        self.camera = camera
        self.out_size = size
        self._maps = _maps(camera, key)
        self._source_shape = (camera.frame_size[1], camera.frame_size[0])
        self._remap = _remap(camera, key)

    def convert(self, frame: np.ndarray) -> np.ndarray:
        """Resample one fisheye frame (``H×W`` or ``H×W×C``); pixels the lens does not image are 0.

        Raises
        ------
        OmnibenchError
            The frame size differs from the camera's ``frame_size``.
        """
        if frame.shape[:2] != self._source_shape:
            raise OmnibenchError("frame", f"fisheye frame is {frame.shape[1]}x{frame.shape[0]} but the camera is "
                                 f"calibrated for {self._source_shape[1]}x{self._source_shape[0]}")
        return self._remap(frame)
