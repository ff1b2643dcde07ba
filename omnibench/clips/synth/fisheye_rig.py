"""The lens of the synthetic downward-fisheye rig (``docs/fisheye.md``).

:func:`rig_lens` turns a scene's :class:`~omnibench.clips.synth.spec.FisheyeRigSpec` into the
:class:`~omnibench.camera.fisheye.FisheyeCamera` whose rays the renderer traces and whose
``camera.fisheye`` block the clip carries, so that the ground distances ``omnibench run``
computes from boxes and the renderer's exact ones come from one camera model.
:func:`rig_mounting` is the pole the rig stands on (the THETA's position and heading, the
rig's height; the lens's tilt lives in its rays, not in the pole).
"""

from __future__ import annotations

from omnibench.camera.fisheye import FisheyeCamera
from omnibench.clips.synth.spec import CameraSpec, FisheyeRigSpec


def rig_lens(rig: FisheyeRigSpec) -> FisheyeCamera:
    """The calibrated fisheye camera of ``rig``: circle centred in the frame, ``θmax = fov_deg / 2``."""
    w, h = rig.image_size
    radius = rig.circle_radius_px if rig.circle_radius_px is not None else min(w, h) / 2.0
    return FisheyeCamera((w, h), w / 2.0 - 0.5, h / 2.0 - 0.5, radius, rig.fov_deg / 2.0, rig.model,
                         height_m=rig.height_m, tilt_deg=rig.tilt_deg, roll_deg=rig.roll_deg)


def rig_mounting(camera: CameraSpec, rig: FisheyeRigSpec) -> CameraSpec:
    """The pole of the fisheye rig: ``camera``'s corner, heading and sway at the rig's height, untilted.

    The tilt is not applied to the pole: :meth:`FisheyeCamera.pixel_to_direction` gives rays in the
    level frame (tilt included), which the pole only turns by its heading (and sway).
    """
    return camera.model_copy(update={"height_m": rig.height_m, "tilt_deg": 0.0})
