"""Rotated boxes: corners, point-in-box, and IoU by convex polygon clipping.

A rotated box is an axis-aligned box ``(x, y, w, h)`` turned by ``angle_deg`` about its centre,
clockwise on the image (x right, y down), as the fisheye people sets (CEPDOF, HABBOF, WEPDTOF)
give ``[cx, cy, w, h, angle]``. The IoU of two rotated boxes is the area of their intersection
polygon (Sutherland-Hodgman clipping of one rectangle by the other's four edges; both are convex)
over the area of their union. Coordinates are plain (not periodic): callers shift boxes across
the ERP seam before.
"""

from __future__ import annotations

import math

import numpy as np


def corners(x: float, y: float, w: float, h: float, angle_deg: float) -> np.ndarray:
    """The four corners ``(4, 2)`` of a rotated box, clockwise on the image from the top-left one."""
    cx, cy = x + w / 2.0, y + h / 2.0
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    local = np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2]])
    return np.column_stack([cx + local[:, 0] * c - local[:, 1] * s, cy + local[:, 0] * s + local[:, 1] * c])


def inside(dx: np.ndarray, dy: np.ndarray, w: np.ndarray, h: np.ndarray, angle_deg: np.ndarray) -> np.ndarray:
    """Whether offsets ``(dx, dy)`` from box centres lie in the rotated boxes ``w x h`` (broadcastable arrays)."""
    t = np.radians(angle_deg)
    u = dx * np.cos(t) + dy * np.sin(t)
    v = -dx * np.sin(t) + dy * np.cos(t)
    return (np.abs(u) <= w / 2.0) & (np.abs(v) <= h / 2.0)


def aabb_size(w: np.ndarray, h: np.ndarray, angle_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Width and height of the axis-aligned boxes around rotated ``w x h`` boxes."""
    t = np.radians(angle_deg)
    c, s = np.abs(np.cos(t)), np.abs(np.sin(t))
    return w * c + h * s, w * s + h * c


def polygon_area(points: np.ndarray) -> float:
    """Area of a simple polygon ``(n, 2)`` (shoelace formula; 0 for fewer than 3 points)."""
    if len(points) < 3:
        return 0.0
    x, y = points[:, 0], points[:, 1]
    return float(abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))) / 2.0)


def clip_convex(subject: np.ndarray, clipper: np.ndarray) -> np.ndarray:
    """The intersection of two convex polygons (vertices in the same turning order), by Sutherland-Hodgman."""
    orientation = np.sign(_cross(clipper[1] - clipper[0], clipper[2] - clipper[1])) or 1.0
    out = [p for p in subject]
    for a, b in zip(clipper, np.roll(clipper, -1, axis=0), strict=True):
        if not out:
            break
        pts, out = out, []
        for p, q in zip(pts, pts[1:] + pts[:1], strict=True):
            p_in = orientation * _cross(b - a, p - a) >= 0
            q_in = orientation * _cross(b - a, q - a) >= 0
            if p_in:
                out.append(p)
            if p_in != q_in:
                d = q - p
                denom = _cross(b - a, d)
                out.append(p + d * (_cross(b - a, a - p) / denom))
    return np.array(out).reshape(-1, 2)


def rotated_iou(a: tuple[float, float, float, float, float], b: tuple[float, float, float, float, float]) -> float:
    """IoU of two rotated boxes ``(x, y, w, h, angle_deg)`` (0 when either has no area or a NaN)."""
    if not all(math.isfinite(v) for v in (*a, *b)):
        return 0.0
    area_a, area_b = a[2] * a[3], b[2] * b[3]
    if area_a <= 0 or area_b <= 0:
        return 0.0
    inter = polygon_area(clip_convex(corners(*a), corners(*b)))
    union = area_a + area_b - inter
    return float(inter / union) if union > 0 else 0.0


def _cross(u: np.ndarray, v: np.ndarray) -> float:
    return float(u[0] * v[1] - u[1] * v[0])
