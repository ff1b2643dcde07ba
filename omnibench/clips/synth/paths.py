"""Ground paths of actors: polylines parametrised by arc length."""

from __future__ import annotations

import numpy as np


class Path2D:
    """A polyline on the ground, parametrised by arc length ``s`` in metres.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Waypoints ``(x, z)``; consecutive duplicates are dropped.
    """

    def __init__(self, points: np.ndarray) -> None:
        pts = np.asarray(points, np.float64)
        keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9])
        self.points = pts[keep]
        seg = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        self.cumulative = np.concatenate([[0.0], np.cumsum(seg)])
        self.length = float(self.cumulative[-1])

    def position(self, s: np.ndarray | float) -> np.ndarray:
        """Points ``(..., 2)`` at arc lengths ``s`` (clamped to the path)."""
        s = np.clip(np.asarray(s, np.float64), 0.0, self.length)
        return np.stack([np.interp(s, self.cumulative, self.points[:, 0]),
                         np.interp(s, self.cumulative, self.points[:, 1])], axis=-1)

    def heading(self, s: np.ndarray | float) -> np.ndarray:
        """Direction of travel at ``s`` as an angle from ``+z`` towards ``+x`` (radians)."""
        s = np.asarray(s, np.float64)
        ahead = self.position(s + 0.5) - self.position(s - 0.5)
        return np.arctan2(ahead[..., 0], ahead[..., 1])

    def arc_length_of(self, index: int) -> float:
        """Arc length of waypoint ``index`` of the (deduplicated) polyline."""
        return float(self.cumulative[index])


def bezier(p0: np.ndarray, control: np.ndarray, p1: np.ndarray, n: int = 24) -> np.ndarray:
    """Points of the quadratic Bézier curve ``p0 → p1`` with one control point (turns)."""
    t = np.linspace(0.0, 1.0, n)[:, None]
    return (1 - t) ** 2 * p0 + 2 * (1 - t) * t * control + t**2 * p1
