"""Dual-fisheye <-> equirectangular resampling for Theta-style frames (``docs/reconstructions.md#lens-model``).

Forward (what detectors run every frame): for every ERP output pixel the direction
``d`` (level frame) is rotated into the camera frame (optional zenith correction,
:mod:`omnibench.camera.rotation`), projected into the front lens
(``θ_f = arccos d_z``, ``ψ_f = atan2(d_y, d_x) + ψ0_f``) or the rear lens
(``θ_r = π − θ_f``, ``ψ_r = atan2(d_y, −d_x) + ψ0_r``), and placed at
``(cx + r cos ψ, cy − r sin ψ)`` with ``r = R90·ρ(θ)``. The maps are built once with
whole-array numpy, converted to fixed point (``cv2.convertMaps(..., CV_16SC2)``) and
kept in a small module-level LRU keyed by (calibration, ERP size, blend, rotation).

Stitching (``docs/reconstructions.md#stitching-and-zenith-correction``): a hard seam at θ = 90° by default — the ERP is then exactly one
``cv2.remap`` of the dual-fisheye frame; with ``blend_deg = β > 0`` the overlap is
feathered with a linear ramp ``w_f = clip(0.5 + (θ_r − θ_f)/(2β), 0, 1)``
(the hard-seam remap, then both lenses remapped and ``cv2.blendLinear``-ed over the
band pixels only). Pixels no lens images come out 0.

Inverse (``docs/reconstructions.md#lens-model``): :func:`fisheye_directions` gives the camera-frame ray of every
dual-fisheye pixel (the synthetic renderer casts them) and :func:`erp_to_fisheye`
resamples an ERP image into a dual-fisheye frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np

from omnibench.camera.bilinear import FixedPointRemap
from omnibench.camera.calibration import DualFisheyeCalibration, LensCalibration
from omnibench.camera.erp import direction_to_erp, erp_to_direction
from omnibench.camera.rotation import rotation_from_key, rotation_key
from omnibench.camera.sizes import image_size
from omnibench.errors import OmnibenchError

#: Map coordinate used for "no source pixel": far enough outside the frame that
#: bilinear interpolation with ``BORDER_CONSTANT`` returns exactly 0 (shared with :mod:`omnibench.camera.fisheye`).
OUTSIDE = -16.0
_MAP_CACHE_SIZE = 8
_BAND_COLUMNS = 1024


def direction_to_lens_pixel(
    d: np.ndarray, lens: LensCalibration, rear: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Project camera-frame directions ``(..., 3)`` into one lens (``docs/reconstructions.md#lens-model``).

    Parameters
    ----------
    d : ndarray
        Unit directions, camera frame; float32 input is computed in float32 (the
        map builder uses this for speed), anything else in float64.
    lens : LensCalibration
        The lens.
    rear : bool
        True for the rear lens (looks along ``−z``; its "right" is camera left).

    Returns
    -------
    x, y : ndarray
        Source pixel coordinates (pixel ``(i, j)`` centred at ``(i, j)``).
    theta : ndarray
        Angle from that lens's optical axis (radians); the point is imaged only if
        ``theta <= lens.theta_max_deg``.
    """
    d = np.asarray(d)
    if d.dtype != np.float32:
        d = d.astype(np.float64, copy=False)
    dx, dy, dz = d[..., 0], d[..., 1], d[..., 2]
    if rear:
        dx, dz = -dx, -dz
    theta = np.arccos(np.clip(dz, -1.0, 1.0))
    psi = np.arctan2(dy, dx)
    if lens.roll_deg:
        psi += d.dtype.type(math.radians(lens.roll_deg))
    r = lens.radius_px(theta).astype(d.dtype, copy=False)
    return lens.cx + r * np.cos(psi), lens.cy - r * np.sin(psi), theta


def lens_pixel_to_direction(
    x: np.ndarray, y: np.ndarray, lens: LensCalibration, rear: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Camera-frame unit direction of source pixels of one lens (``docs/reconstructions.md#lens-model``).

    Returns
    -------
    d : ndarray
        Directions ``(..., 3)`` float64.
    valid : ndarray of bool
        True where the pixel lies inside the image circle at ``lens.theta_max_deg``.
    """
    dx = np.asarray(x, dtype=np.float64) - lens.cx
    dy = lens.cy - np.asarray(y, dtype=np.float64)
    r = np.hypot(dx, dy)
    psi = np.arctan2(dy, dx) - math.radians(lens.roll_deg)
    theta = lens.angle_of_radius(r)
    sin_theta = np.sin(theta)
    sign = -1.0 if rear else 1.0
    d = np.stack((sign * sin_theta * np.cos(psi), sin_theta * np.sin(psi), sign * np.cos(theta)), axis=-1)
    return d, r <= lens.max_radius_px


def fisheye_to_direction(x: np.ndarray, y: np.ndarray, calib: DualFisheyeCalibration) -> tuple[np.ndarray, np.ndarray]:
    """Camera-frame direction of dual-fisheye pixel coordinates (either circle).

    Each point belongs to the lens whose image circle it is relatively closest to
    (distance / circle radius); it is valid only inside that circle.

    Returns
    -------
    d : ndarray
        ``(..., 3)`` float64 unit directions (0 where invalid).
    valid : ndarray of bool
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    d_front, valid_front = lens_pixel_to_direction(x, y, calib.front, rear=False)
    d_rear, valid_rear = lens_pixel_to_direction(x, y, calib.rear, rear=True)
    rel_front = np.hypot(x - calib.front.cx, y - calib.front.cy) / calib.front.max_radius_px
    rel_rear = np.hypot(x - calib.rear.cx, y - calib.rear.cy) / calib.rear.max_radius_px
    use_front = rel_front <= rel_rear
    valid = np.where(use_front, valid_front, valid_rear)
    d = np.where(use_front[..., None], d_front, d_rear)
    d[~valid] = 0.0
    return d, valid


def direction_to_fisheye(d: np.ndarray, calib: DualFisheyeCalibration) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dual-fisheye pixel of camera-frame directions, hard seam at 90° (``docs/reconstructions.md#lens-model``).

    Returns
    -------
    x, y : ndarray
        Source pixel coordinates in the lens that images ``d`` nearer its axis.
    rear : ndarray of bool
        True where the rear lens was used.
    """
    d = np.asarray(d, dtype=np.float64)
    xf, yf, _ = direction_to_lens_pixel(d, calib.front, rear=False)
    xr, yr, _ = direction_to_lens_pixel(d, calib.rear, rear=True)
    rear = d[..., 2] < 0.0
    return np.where(rear, xr, xf), np.where(rear, yr, yf), rear


@lru_cache(maxsize=4)
def fisheye_directions(calib: DualFisheyeCalibration) -> tuple[np.ndarray, np.ndarray]:
    """Camera-frame unit ray of every dual-fisheye pixel centre (cached per calibration).

    Parameters
    ----------
    calib : DualFisheyeCalibration
        Calibration; its ``frame_size`` is the frame size.

    Returns
    -------
    dirs : ndarray
        ``(H, W, 3)`` float32 unit directions (0 outside the image circles), read-only.
    valid : ndarray
        ``(H, W)`` bool, False outside both image circles at ``theta_max_deg``; read-only.
    """
    width, height = calib.frame_size
    x, y = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    d, valid = fisheye_to_direction(x, y, calib)
    return _read_only(d.astype(np.float32)), _read_only(valid)


@dataclass(frozen=True)
class _ForwardMaps:
    """Fixed-point maps of one (calibration, ERP size, blend, rotation).

    ``hard`` covers the whole ERP. With feathering, the pixels of the overlap band
    (both weights strictly between 0 and 1) are listed in ``band_index`` (flat ERP
    indices) with maps into each lens and the lens weights, all laid out as blocks
    of :data:`_BAND_COLUMNS` columns (padded at the end).
    """

    hard: tuple[np.ndarray, np.ndarray]
    band_index: np.ndarray | None = None
    band_front: tuple[np.ndarray, np.ndarray] | None = None
    band_rear: tuple[np.ndarray, np.ndarray] | None = None
    band_weight_front: np.ndarray | None = None
    band_weight_rear: np.ndarray | None = None


def _read_only(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


def fixed_point_maps(map_x: np.ndarray, map_y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Float source-coordinate maps as read-only fixed-point ``cv2.remap`` maps (``CV_16SC2`` + ``CV_16UC1``)."""
    map1, map2 = cv2.convertMaps(map_x.astype(np.float32), map_y.astype(np.float32), cv2.CV_16SC2)
    return _read_only(map1), _read_only(map2)


def _lens_map(
    d: np.ndarray, lens: LensCalibration, other: LensCalibration, rear: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Source coordinates of ``d`` in one lens, :data:`OUTSIDE` where that lens does not image it.

    A lens does not image ``d`` past its ``theta_max_deg``, nor where the source point
    would lie in the other lens's image circle (same rule as :func:`fisheye_to_direction`).
    Returns ``x, y, theta, imaged``.
    """
    x, y, theta = direction_to_lens_pixel(d, lens, rear)
    own = np.hypot(x - lens.cx, y - lens.cy) / lens.max_radius_px
    foreign = np.hypot(x - other.cx, y - other.cy) / other.max_radius_px
    imaged = (theta <= math.radians(lens.theta_max_deg)) & (own <= foreign)
    x[~imaged] = OUTSIDE
    y[~imaged] = OUTSIDE
    return x, y, theta, imaged


@lru_cache(maxsize=_MAP_CACHE_SIZE)
def _forward_maps(
    calib: DualFisheyeCalibration, erp_size: tuple[int, int], blend_deg: float, rot_key: tuple[float, ...] | None
) -> _ForwardMaps:
    width, height = erp_size
    # the ERP grid is separable: broadcasting a row of u against a column of v keeps
    # the trigonometry 1-D; the per-pixel lens projection runs in float32
    d = erp_to_direction(np.arange(width)[None, :], np.arange(height)[:, None], erp_size)
    rotation = rotation_from_key(rot_key)
    if rotation is not None:
        d = d @ rotation.T
    d = d.astype(np.float32)
    xf, yf, theta_f, imaged_f = _lens_map(d, calib.front, calib.rear, rear=False)
    xr, yr, theta_r, imaged_r = _lens_map(d, calib.rear, calib.front, rear=True)
    # hard seam at 90°; a direction only one lens images goes to that lens
    use_front = imaged_f & ((theta_f <= theta_r) | ~imaged_r)
    hard_x, hard_y = np.where(use_front, xf, xr), np.where(use_front, yf, yr)
    hard = fixed_point_maps(hard_x, hard_y)
    if blend_deg <= 0.0:
        return _ForwardMaps(hard)
    ramp = np.clip(0.5 + (theta_r - theta_f) / (2.0 * math.radians(blend_deg)), 0.0, 1.0)
    # outside the band one weight is 1 and the hard map is already right
    band = imaged_f & imaged_r & (ramp > 0.0) & (ramp < 1.0)
    weight = _as_block(ramp[band], 0.0).astype(np.float32)
    return _ForwardMaps(
        hard,
        _read_only(np.flatnonzero(band)),
        fixed_point_maps(_as_block(xf[band], OUTSIDE), _as_block(yf[band], OUTSIDE)),
        fixed_point_maps(_as_block(xr[band], OUTSIDE), _as_block(yr[band], OUTSIDE)),
        _read_only(weight),
        _read_only(1.0 - weight),
    )


@lru_cache(maxsize=_MAP_CACHE_SIZE)
def _hard_remap(
    calib: DualFisheyeCalibration, erp_size: tuple[int, int], blend_deg: float, rot_key: tuple[float, ...] | None
) -> FixedPointRemap:
    """The hard-seam ``cv2.remap`` of 8-bit BGR frames as a compiled loop (same bytes, ``docs/gmm.md``)."""
    map1, map2 = _forward_maps(calib, erp_size, blend_deg, rot_key).hard
    return FixedPointRemap(map1, map2, (calib.frame_size[1], calib.frame_size[0]))


def _as_block(values: np.ndarray, fill: float) -> np.ndarray:
    """A 1-D list of band values as a ``rows × _BAND_COLUMNS`` image (``cv2.remap`` sizes are < 32767)."""
    rows = max(1, -(-values.size // _BAND_COLUMNS))
    block = np.full(rows * _BAND_COLUMNS, fill, dtype=values.dtype)
    block[: values.size] = values
    return block.reshape(rows, _BAND_COLUMNS)


class ErpConverter:
    """Dual-fisheye frame -> ERP image with maps built once (``docs/reconstructions.md#stitching-and-zenith-correction``).

    Parameters
    ----------
    calib : DualFisheyeCalibration
        Lens calibration; frames given to :meth:`convert` must have its ``frame_size``.
    erp_size : tuple of int
        ``(W, H)`` of the ERP output.
    blend_deg : float
        Feather band ``β`` in degrees (0 = hard seam at 90°, the default, ``docs/reconstructions.md#stitching-and-zenith-correction``).
        Must satisfy ``90 + β/2 <= theta_max_deg`` of both lenses.
    rotation : ndarray or None
        Level-to-camera rotation (:func:`omnibench.camera.rotation.zenith_rotation`).
    """

    def __init__(
        self,
        calib: DualFisheyeCalibration,
        erp_size: tuple[int, int],
        blend_deg: float = 0.0,
        rotation: np.ndarray | None = None,
    ) -> None:
        calib.front.validate("lens.front")
        calib.rear.validate("lens.rear")
        self.calib = calib
        self.erp_size = image_size(erp_size, "erp_size")
        limit = 2.0 * (min(calib.front.theta_max_deg, calib.rear.theta_max_deg) - 90.0)
        if not (math.isfinite(blend_deg) and 0.0 <= blend_deg <= limit):
            raise OmnibenchError("blend_deg", f"must lie in [0, {limit:g}] degrees for this lens, got {blend_deg}")
        self.blend_deg = float(blend_deg)
        key = rotation_key(rotation)
        self.rotation = rotation_from_key(key)
        self._maps = _forward_maps(calib, self.erp_size, self.blend_deg, key)
        self._hard_remap = _hard_remap(calib, self.erp_size, self.blend_deg, key)
        self._source_shape = (calib.frame_size[1], calib.frame_size[0])

    @property
    def maps(self) -> tuple[np.ndarray, np.ndarray]:
        """Hard-seam fixed-point maps ``(map1 CV_16SC2, map2 CV_16UC1)`` for ``cv2.remap``."""
        return self._maps.hard

    def convert(self, frame: np.ndarray) -> np.ndarray:
        """Resample one dual-fisheye frame (``H×W`` or ``H×W×C``, any ``cv2.remap`` dtype) to ERP.

        8-bit BGR frames go through :class:`omnibench.camera.bilinear.FixedPointRemap`
        (``cv2.remap``'s bytes from a compiled loop), other frames through ``cv2.remap``.

        Raises
        ------
        OmnibenchError
            The frame size differs from the calibration's ``frame_size``.
        """
        if frame.shape[:2] != self._source_shape:
            raise OmnibenchError(
                "frame",
                f"dual-fisheye frame is {frame.shape[1]}x{frame.shape[0]} but the lens calibration is for "
                f"{self._source_shape[1]}x{self._source_shape[0]}",
            )
        maps = self._maps
        erp = self._hard_remap(frame)
        if maps.band_index is None or maps.band_index.size == 0:
            return erp
        front = cv2.remap(frame, *maps.band_front, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
        rear = cv2.remap(frame, *maps.band_rear, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
        blended = cv2.blendLinear(front, rear, maps.band_weight_front, maps.band_weight_rear)
        channels = erp.shape[2] if erp.ndim == 3 else 1
        erp.reshape(-1, channels)[maps.band_index] = blended.reshape(-1, channels)[: maps.band_index.size]
        return erp


@lru_cache(maxsize=_MAP_CACHE_SIZE)
def _inverse_remap(
    calib: DualFisheyeCalibration, erp_size: tuple[int, int], rot_key: tuple[float, ...] | None, pad: int
) -> FixedPointRemap:
    """The ERP -> dual-fisheye ``cv2.remap`` of a padded ERP image (8-bit BGR through the compiled loop)."""
    width, height = erp_size
    return FixedPointRemap(*_inverse_maps(calib, erp_size, rot_key, pad), (height + 2 * pad, width + 2 * pad))


@lru_cache(maxsize=_MAP_CACHE_SIZE)
def _inverse_maps(
    calib: DualFisheyeCalibration, erp_size: tuple[int, int], rot_key: tuple[float, ...] | None, pad: int
) -> tuple[np.ndarray, np.ndarray]:
    dirs, valid = fisheye_directions(calib)
    d = dirs.astype(np.float64)
    rotation = rotation_from_key(rot_key)
    if rotation is not None:
        d = d @ rotation  # level = Rᵀ · camera, row-vector form
    u, v = direction_to_erp(d, erp_size)
    u += pad
    v += pad
    u[~valid] = OUTSIDE
    v[~valid] = OUTSIDE
    return fixed_point_maps(u, v)


def erp_to_fisheye(
    erp_image: np.ndarray, calib: DualFisheyeCalibration, rotation: np.ndarray | None = None
) -> np.ndarray:
    """Resample an ERP image into a dual-fisheye frame of ``calib.frame_size`` (``docs/reconstructions.md#lens-model``).

    The ERP is wrapped horizontally (longitude is periodic) and edge-replicated
    vertically before one bilinear remap (``cv2.remap``'s bytes; 8-bit BGR images through
    :class:`~omnibench.camera.bilinear.FixedPointRemap`); pixels outside both image circles are 0.

    Parameters
    ----------
    erp_image : ndarray
        ``H×W`` or ``H×W×C`` level ERP image (any ``cv2.remap`` dtype).
    calib : DualFisheyeCalibration
        Target lens calibration.
    rotation : ndarray or None
        Level-to-camera rotation, as for :class:`ErpConverter`.

    Returns
    -------
    ndarray
        Dual-fisheye frame, same dtype and channels as ``erp_image``.
    """
    if erp_image.ndim not in (2, 3) or erp_image.shape[0] < 2 or erp_image.shape[1] < 2:
        raise OmnibenchError("erp_image", f"must be an HxW or HxWxC image, got shape {erp_image.shape}")
    pad = 2
    erp_size = (erp_image.shape[1], erp_image.shape[0])
    remap = _inverse_remap(calib, erp_size, rotation_key(rotation), pad)
    padded = cv2.copyMakeBorder(erp_image, 0, 0, pad, pad, cv2.BORDER_WRAP)
    padded = cv2.copyMakeBorder(padded, pad, pad, 0, 0, cv2.BORDER_REPLICATE)
    return remap(padded)
