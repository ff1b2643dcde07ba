"""The camera model of a clip, read from its ``ClipInfo.camera`` data block.

The block (YAML/JSON in a clip's metadata) has these keys, all optional::

    camera:
      height_m: 3.0          # camera height above a flat road, metres ([P] Sec. V: 3 m)
      lens:                  # dual-fisheye calibration, omnibench.camera.calibration
        frame_size: [1280, 640]
        model: theta_table   # theta_table | equidistant | kannala_brandt
        k: [k1, k2, k3, k4]  # kannala_brandt only
        theta_max_deg: 100.0
        front_side: left     # left | right
        front: {cx: 320.0, cy: 320.0, r90: 282.88, roll_deg: 0.0}
        rear:  {cx: 960.0, cy: 320.0, r90: 282.88, roll_deg: 0.0}
      zenith:                # tilt of a dual-fisheye camera, omnibench.camera.rotation
        pitch_deg: 0.0
        roll_deg: 0.0
        yaw_deg: 0.0
      perspective:           # ground calibration of a pinhole clip, omnibench.camera.perspective
        focal_px: 800.0      # focal length in pixels at frame_size
        tilt_deg: 12.0       # downward tilt of the optical axis
        frame_size: [320, 240]   # size focal_px refers to (default: the clip's frame size)
      fisheye:               # one downward fisheye lens instead, omnibench.camera.fisheye
        model: equidistant   # equidistant | equisolid | stereographic | orthographic | table
        cx: 639.5            # image-circle centre (default: the frame centre)
        cy: 479.5
        radius_px: 480.0     # image-circle radius at theta_max_deg (default: min(W, H)/2)
        theta_max_deg: 90.0
        table: [[0, 0], [45, 0.8], [90, 1.5]]   # table model only: [theta_deg, radius] rows
        tilt_deg: 0.0        # 0 = straight down, 90 = horizontal
        roll_deg: 0.0
        frame_size: [1280, 960]  # size the numbers refer to (default: the clip's frame size)

Other top-level keys are left to other packages. ``lens`` and ``zenith`` apply to
``dual_fisheye`` clips (an ``equirect`` clip is taken to be level already);
``perspective`` and ``fisheye`` (one or the other) apply to ``perspective`` clips — RECON: a
single-fisheye clip is a ``perspective`` clip (plain, non-periodic frames that detectors read
as they are) whose block says the lens is a fisheye. A distance is only ever computed from a
calibrated camera: without ``height_m`` (and, for pinhole clips, ``focal_px`` and
``tilt_deg``; a fisheye needs only the height) the geometry is None and distances stay unknown.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from omnibench.camera import sizes
from omnibench.camera.calibration import DualFisheyeCalibration
from omnibench.camera.ground import GroundGeometry
from omnibench.camera.perspective import PinholeCamera
from omnibench.camera.rotation import rotation_from_mapping
from omnibench.clips.model import ClipInfo
from omnibench.errors import OmnibenchError, unknown_key

if TYPE_CHECKING:
    # the fisheye and ERP converters load OpenCV and the compiled remap kernels: imported where a clip needs them
    from omnibench.camera.dualfisheye import ErpConverter
    from omnibench.camera.fisheye import FisheyeCamera, FisheyeConverter

_PERSPECTIVE_KEYS = {"focal_px", "tilt_deg", "frame_size"}


def _where(info: ClipInfo, key: str) -> str:
    return f"{info.source or info.clip_id} camera.{key}"


def _block(info: ClipInfo) -> Mapping[str, Any]:
    camera = info.camera or {}
    if not isinstance(camera, Mapping):
        raise OmnibenchError(f"{info.source or info.clip_id} camera", "the camera block must be a mapping")
    return camera


def _height(info: ClipInfo) -> float | None:
    value = _block(info).get("height_m")
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not (math.isfinite(value) and value > 0):
        raise OmnibenchError(_where(info, "height_m"), f"must be a positive number of metres, got {value!r}")
    return float(value)


def _pinhole(info: ClipInfo, height_m: float | None) -> PinholeCamera:
    block = _block(info).get("perspective") or {}
    if not isinstance(block, Mapping):
        raise OmnibenchError(_where(info, "perspective"), "must be a mapping of focal_px, tilt_deg, frame_size")
    unknown = set(block) - _PERSPECTIVE_KEYS
    if unknown:
        raise OmnibenchError(_where(info, f"perspective.{sorted(unknown)[0]}"),
                             unknown_key(sorted(unknown)[0], _PERSPECTIVE_KEYS))
    size = sizes.image_size(block.get("frame_size", info.frame_size), _where(info, "perspective.frame_size"))
    try:
        return PinholeCamera(size, block.get("focal_px"), height_m, block.get("tilt_deg"))
    except OmnibenchError as exc:
        raise OmnibenchError(f"{info.source or info.clip_id} {exc.where}", exc.what) from None


def fisheye_for(info: ClipInfo) -> FisheyeCamera | None:
    """The single-fisheye camera of a clip (its ``camera.fisheye`` block) at its frame size, or None without one.

    Raises
    ------
    OmnibenchError
        A malformed block, a block on a 360° clip, or both ``fisheye`` and ``perspective``.
    """
    block = _block(info)
    if "fisheye" not in block:
        return None
    if info.projection != "perspective":
        raise OmnibenchError(_where(info, "fisheye"), f"a single-fisheye camera needs projection perspective "
                             f"(plain frames), not {info.projection}")
    if "perspective" in block:
        raise OmnibenchError(_where(info, "fisheye"), "give either a perspective or a fisheye block, not both")
    from omnibench.camera.fisheye import FisheyeCamera

    return FisheyeCamera.from_mapping(block["fisheye"], info.frame_size, _height(info), _where(info, "fisheye"))


def fisheye_converter_for(info: ClipInfo, out_size: tuple[int, int], view: str = "erp",
                          focal_px: float | None = None, tilt_deg: float | None = None) -> FisheyeConverter:
    """The fisheye -> ERP / pinhole converter of a single-fisheye clip (``docs/reconstructions.md#lens-model``; ``docs/fisheye.md``)."""
    camera = fisheye_for(info)
    if camera is None:
        raise OmnibenchError(_where(info, "fisheye"), "this clip has no fisheye camera block")
    from omnibench.camera.fisheye import FisheyeConverter

    return FisheyeConverter(camera, out_size, view, focal_px, tilt_deg)


def geometry_for(info: ClipInfo, image_size: tuple[int, int]
                 ) -> GroundGeometry | PinholeCamera | FisheyeCamera | None:
    """Ground model of a clip at a given image resolution, or None when uncalibrated.

    Parameters
    ----------
    info : ClipInfo
        The clip; its ``projection`` and ``camera`` block (module docstring) decide.
    image_size : tuple of int
        ``(W, H)`` of the images the boxes refer to: the (processing or reference) ERP
        size for ``dual_fisheye``/``equirect`` clips, the (possibly resized) frame for
        ``perspective`` clips.

    Returns
    -------
    GroundGeometry or PinholeCamera or FisheyeCamera or None
        :class:`GroundGeometry` for 360° clips with ``height_m``; a calibrated
        :class:`PinholeCamera` for perspective clips with ``height_m``, ``focal_px`` and
        ``tilt_deg``; a :class:`FisheyeCamera` for perspective clips with a ``fisheye``
        block and ``height_m``; otherwise None (distance unknown, never invented).

    Raises
    ------
    OmnibenchError
        A malformed camera block (naming the clip and the key).
    """
    size = sizes.image_size(image_size, "image_size")
    height_m = _height(info)
    fisheye = fisheye_for(info)
    if fisheye is not None:
        return fisheye.scaled_to(size) if fisheye.calibrated else None
    if info.projection in ("dual_fisheye", "equirect"):
        return None if height_m is None else GroundGeometry(height_m, size)
    camera = _pinhole(info, height_m)
    return camera.scaled_to(size) if camera.calibrated else None


def calibration_for(info: ClipInfo) -> DualFisheyeCalibration:
    """Lens calibration of a dual-fisheye clip: its ``camera.lens`` block, else the THETA default.

    The result always refers to the clip's ``frame_size`` (a block written for another
    resolution is rescaled).
    """
    if info.projection != "dual_fisheye":
        raise OmnibenchError(
            _where(info, "lens"), f"only dual_fisheye clips have a lens calibration, not {info.projection}"
        )
    return DualFisheyeCalibration.from_mapping(_block(info).get("lens"), info.frame_size, where=_where(info, "lens"))


def rotation_for(info: ClipInfo) -> np.ndarray | None:
    """Zenith rotation of a dual-fisheye clip (``camera.zenith``), None when level."""
    return rotation_from_mapping(_block(info).get("zenith"), where=_where(info, "zenith"))


def converter_for(info: ClipInfo, erp_size: tuple[int, int], blend_deg: float = 0.0) -> ErpConverter:
    """The dual-fisheye -> ERP converter of a clip: its calibration and zenith rotation (``docs/reconstructions.md#stitching-and-zenith-correction``)."""
    from omnibench.camera.dualfisheye import ErpConverter

    return ErpConverter(
        calibration_for(info), sizes.image_size(erp_size, "erp_size"), blend_deg=blend_deg, rotation=rotation_for(info)
    )
