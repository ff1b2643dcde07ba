"""The camera on its pole: position, heading, tilt and wind sway ([P] Sec. II-A).

The camera stands at the south-west corner of the intersection, ``height_m`` above the
road (3 m in [P]), its front lens looking along ``yaw_deg`` (from north towards east; 45°
= towards the centre of the intersection), optionally tilted down by ``tilt_deg``. The
``wind`` preset sways it by a fraction of a degree (the moving-camera case of [S2]) as two
incommensurate sinusoids in pitch and roll (RECON).
"""

from __future__ import annotations

import math

import numpy as np

from omnibench.clips.synth.spec import CameraSpec


def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array(((1.0, 0.0, 0.0), (0.0, c, s), (0.0, -s, c)))


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array(((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c)))


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array(((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0)))


class CameraRig:
    """Camera centre and camera-to-world rotation over time.

    Parameters
    ----------
    spec : CameraSpec
        Mounting.
    sway_phase : tuple of float
        Phases of the pitch and roll sway (drawn from the clip's seed).
    """

    def __init__(self, spec: CameraSpec, sway_phase: tuple[float, float] = (0.0, 0.0)) -> None:
        self.spec = spec
        self.height = spec.height_m
        self.centre = np.array((-spec.corner_offset_m, spec.height_m, -spec.corner_offset_m))
        self.foot = np.array((self.centre[0], self.centre[2]))
        self.yaw = math.radians(spec.yaw_deg)
        self.sway_phase = sway_phase
        # tilt_deg > 0 looks down: the optical axis z gets a negative y component
        self._level = _rot_y(self.yaw) @ _rot_x(math.radians(spec.tilt_deg))

    @property
    def sways(self) -> bool:
        """True when the rotation changes over time."""
        return self.spec.sway_deg > 0

    def rotation(self, t: float) -> np.ndarray:
        """Camera-to-world rotation ``R`` at time ``t`` (``d_world = R @ d_camera``)."""
        if not self.sways:
            return self._level
        a = math.radians(self.spec.sway_deg)
        w = 2 * math.pi * self.spec.sway_hz
        pitch = a * math.sin(w * t + self.sway_phase[0])
        roll = 0.6 * a * math.sin(1.37 * w * t + self.sway_phase[1])
        return self._level @ _rot_x(pitch) @ _rot_z(roll)

    def ground_xy(self, x: float, z: float) -> tuple[float, float]:
        """World ground point -> camera-foot ground coordinates ``(X, Z)`` (``X = d sin λ``, ``Z = d cos λ``)."""
        return self.ground_vector(x - self.foot[0], z - self.foot[1])

    def ground_vector(self, dx: float, dz: float) -> tuple[float, float]:
        """World ground vector (a displacement or a velocity) -> camera-foot ground axes."""
        s, c = math.sin(self.yaw), math.cos(self.yaw)
        return (dx * c - dz * s, dx * s + dz * c)

    def to_camera(self, points: np.ndarray, rotation: np.ndarray) -> np.ndarray:
        """World points ``(n, 3)`` -> camera-frame vectors from the camera centre."""
        return (np.asarray(points, np.float64) - self.centre) @ rotation
