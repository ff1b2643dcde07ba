"""The constant-velocity Kalman filter of [P] Sec. IV-A on filterpy (``docs/reconstructions.md#kalman-noise-and-update``).

State ``[x, vx, y, vy]`` in pixels and pixels per frame, ``dt`` = 1 frame (RECON, register
item 10), ``F = [[1, dt], [0, 1]]`` per axis ([P] Eqs. 12-16 with ``u = a_t = 0``: the
acceleration is never defined, so the model is constant velocity), ``H`` picks the
positions. ``x`` is unwrapped: the caller aligns every measurement next to the prediction.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # filterpy imports scipy.stats (a second): loaded when a filter is first made
    from filterpy.kalman import KalmanFilter

_H = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])


def transition(dt: float) -> np.ndarray:
    """``F`` for state ``[x, vx, y, vy]`` and a step of ``dt`` frames."""
    return np.array([[1.0, dt, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, dt], [0.0, 0.0, 0.0, 1.0]])


def process_noise(dt: float, sigma_a: float) -> np.ndarray:
    """Piecewise white-acceleration ``Q`` (block diagonal for ``[x, vx, y, vy]``); zero when ``sigma_a`` is 0."""
    if sigma_a == 0.0:
        return np.zeros((4, 4))
    from filterpy.common import Q_discrete_white_noise

    return Q_discrete_white_noise(dim=2, dt=dt, var=sigma_a**2, block_size=2, order_by_dim=True)


def constant_velocity_filter(x: float, y: float, *, sigma_z: float, sigma_a: float, sigma_v0: float) -> KalmanFilter:
    """A filter started at ``(x, y)`` with zero velocity ([P] Sec. IV-A: ``v0 = 0``).

    Parameters
    ----------
    x, y : float
        First detected position ``p_det`` (x unwrapped).
    sigma_z : float
        Detection noise, px (``R = sigma_z² I``; also the initial position spread).
    sigma_a : float
        Acceleration noise, px/frame² (``Q``); 0 gives [P]'s noise-free prediction ``w_t = 0``.
    sigma_v0 : float
        Initial velocity spread, px/frame.
    """
    from filterpy.kalman import KalmanFilter

    kf = KalmanFilter(dim_x=4, dim_z=2)
    kf.x = np.array([x, 0.0, y, 0.0])
    kf.F = transition(1.0)
    kf.H = _H.copy()
    kf.Q = process_noise(1.0, sigma_a)
    kf.R = np.eye(2) * sigma_z**2
    kf.P = np.diag([sigma_z**2, sigma_v0**2, sigma_z**2, sigma_v0**2])
    return kf


def predict(kf: KalmanFilter, dt: float, sigma_a: float) -> tuple[float, float]:
    """Advance ``kf`` by ``dt`` frames and return the predicted position ``p_pred`` (unwrapped)."""
    if dt == 1.0:
        kf.predict()
    else:
        kf.predict(F=transition(dt), Q=process_noise(dt, sigma_a))
    return float(kf.x[0]), float(kf.x[2])


def position(kf: KalmanFilter) -> tuple[float, float]:
    """Current position ``(x, y)`` (x unwrapped)."""
    return float(kf.x[0]), float(kf.x[2])


def velocity(kf: KalmanFilter) -> tuple[float, float]:
    """Current velocity ``(vx, vy)``, px/frame."""
    return float(kf.x[1]), float(kf.x[3])


def position_covariance(kf: KalmanFilter) -> tuple[float, float, float]:
    """Position covariance ``(var_x, cov_xy, var_y)`` of the current state, px²."""
    p = kf.P
    return float(p[0, 0]), float(p[0, 2]), float(p[2, 2])


def replace_state(kf: KalmanFilter, x: float, y: float, vx: float, vy: float, sigma_z: float) -> None:
    """[P]'s update: position set to the detection, velocity to the finite difference (``paper`` mode, ``docs/reconstructions.md#kalman-noise-and-update``).

    The covariance is reset to what the replacement implies (RECON: [P] keeps no
    covariance): ``sigma_z²`` on each position and ``2 sigma_z²`` on each velocity, the
    variance of a difference of two detections.
    """
    kf.x = np.array([x, vx, y, vy])
    kf.P = np.diag([sigma_z**2, 2.0 * sigma_z**2, sigma_z**2, 2.0 * sigma_z**2])
