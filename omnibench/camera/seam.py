"""The periodic ERP seam and the project's one box convention.

An equirectangular (ERP) image of width ``W`` is periodic in ``x``: column ``W`` is
column ``0`` (``docs/reconstructions.md#erp-seam``, RECON).
The whole project uses one box convention:

* a box is ``(x, y, w, h)`` = left, top, width, height in pixels (MOTChallenge order);
* for periodic images ``x`` lies in ``[0, W)`` and ``x + w`` may exceed ``W``: the box
  then runs across the right edge and continues at the left edge;
* for non-periodic images (perspective clips) boxes are ordinary.

Helpers here compare boxes and positions across the seam by shifting one of them by a
multiple of ``W`` to the copy closest to the other, never by cutting a box in two.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, slots=True)
class Box:
    """An axis-aligned box ``(x, y, w, h)`` in pixels, in the periodic-x convention.

    Parameters
    ----------
    x, y : float
        Left and top edge. For periodic images ``0 <= x < W``.
    w, h : float
        Width and height, non-negative. ``x + w`` may exceed ``W`` (the box wraps).
    """

    x: float
    y: float
    w: float
    h: float

    @property
    def centre(self) -> tuple[float, float]:
        """Centre ``(x + w/2, y + h/2)``, unwrapped (may be ``>= W``); see :func:`wrap_x`."""
        return (self.x + self.w / 2.0, self.y + self.h / 2.0)

    @property
    def bottom_centre(self) -> tuple[float, float]:
        """Bottom centre ``(x + w/2, y + h)``: the ground contact point (``docs/reconstructions.md#ground-distance``)."""
        return (self.x + self.w / 2.0, self.y + self.h)

    @property
    def area(self) -> float:
        """Area ``w * h``."""
        return self.w * self.h

    def normalised(self, width: float | None) -> Box:
        """Return the same box with ``x`` wrapped into ``[0, width)`` (no-op if ``width`` is None)."""
        if width is None:
            return self
        return Box(wrap_x(self.x, width), self.y, self.w, self.h)

    def shifted(self, dx: float) -> Box:
        """Return the box moved by ``dx`` along x (no wrapping)."""
        return Box(self.x + dx, self.y, self.w, self.h)

    def scaled(self, sx: float, sy: float) -> Box:
        """Return the box scaled about the origin (change of image resolution)."""
        return Box(self.x * sx, self.y * sy, self.w * sx, self.h * sy)

    def crosses_seam(self, width: float) -> bool:
        """True if the box runs across the right edge of a periodic image of ``width``."""
        return wrap_x(self.x, width) + self.w > width

    def as_tuple(self) -> tuple[float, float, float, float]:
        """``(x, y, w, h)`` as a tuple."""
        return (self.x, self.y, self.w, self.h)


def wrap_x(x: float, width: float) -> float:
    """Wrap an x coordinate into ``[0, width)``."""
    r = math.fmod(x, width)
    if r < 0:
        r += width
    return 0.0 if r >= width else r


def wrap_x_array(x: np.ndarray, width: float) -> np.ndarray:
    """:func:`wrap_x` element-wise (the same values, bit for bit)."""
    r = np.fmod(np.asarray(x, dtype=float), width)
    r = np.where(r < 0, r + width, r)
    return np.where(r >= width, 0.0, r)


def wrapped_dx(a: float, b: float, width: float | None) -> float:
    """Signed difference ``a - b`` taken the short way round a period ``width``.

    The result lies in ``[-width/2, width/2)`` (``width/2`` itself only through float
    rounding), so ``|wrapped_dx(a, b)| == |wrapped_dx(b, a)| <= width/2``; with ``width``
    None it is ``a - b``.
    """
    d = a - b
    if width is None:
        return d
    return (d + width / 2.0) % width - width / 2.0


def wrapped_dx_array(a: np.ndarray, b: np.ndarray | float, width: float | None) -> np.ndarray:
    """Vectorised :func:`wrapped_dx`."""
    d = np.asarray(a, dtype=float) - b
    if width is None:
        return d
    return np.mod(d + width / 2.0, width) - width / 2.0


def centre_distance(a: Box, b: Box, width: float | None) -> float:
    """Euclidean distance between box centres, x taken across the seam when periodic."""
    (ax, ay), (bx, by) = a.centre, b.centre
    return math.hypot(wrapped_dx(ax, bx, width), ay - by)


def align_to(box: Box, reference: Box, width: float | None) -> Box:
    """Shift ``box`` by a multiple of ``width`` to the copy whose centre is closest to ``reference``'s."""
    if width is None:
        return box
    dx = wrapped_dx(box.centre[0], reference.centre[0], width)
    return box.shifted(reference.centre[0] + dx - box.centre[0])


def iou(a: Box, b: Box, width: float | None) -> float:
    """Intersection over union, seam-aware for periodic images of ``width``."""
    b = align_to(b, a, width)
    ix = max(0.0, min(a.x + a.w, b.x + b.w) - max(a.x, b.x))
    iy = max(0.0, min(a.y + a.h, b.y + b.h) - max(a.y, b.y))
    inter = ix * iy
    union = a.area + b.area - inter
    return inter / union if union > 0 else 0.0


def iou_matrix(gt: Sequence[Box], pred: Sequence[Box], width: float | None) -> np.ndarray:
    """IoU of every ground-truth box (rows) with every predicted box (columns), seam-aware."""
    if not gt or not pred:
        return np.zeros((len(gt), len(pred)), dtype=float)
    g, p, dx = _aligned_pairs(gt, pred, width)
    px = g[..., 0] + g[..., 2] / 2 + dx - p[..., 2] / 2  # predicted left edge, aligned to the ground truth
    ix = np.clip(np.minimum(g[..., 0] + g[..., 2], px + p[..., 2]) - np.maximum(g[..., 0], px), 0, None)
    iy = np.clip(np.minimum(g[..., 1] + g[..., 3], p[..., 1] + p[..., 3]) - np.maximum(g[..., 1], p[..., 1]), 0, None)
    inter = ix * iy
    union = g[..., 2] * g[..., 3] + p[..., 2] * p[..., 3] - inter
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(union > 0, inter / union, 0.0)


def centre_distance_matrix(gt: Sequence[Box], pred: Sequence[Box], width: float | None) -> np.ndarray:
    """Centre distances (px) of every ground-truth box (rows) to every prediction (columns), seam-aware."""
    if not gt or not pred:
        return np.zeros((len(gt), len(pred)), dtype=float)
    g, p, dx = _aligned_pairs(gt, pred, width)
    return np.hypot(dx, (p[..., 1] + p[..., 3] / 2) - (g[..., 1] + g[..., 3] / 2))


def _aligned_pairs(
    gt: Sequence[Box], pred: Sequence[Box], width: float | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Box arrays ``(n, 1, 4)`` and ``(1, m, 4)`` and the wrapped centre x offsets pred − gt ``(n, m)``."""
    g = np.array([b.as_tuple() for b in gt], dtype=float)[:, None, :]
    p = np.array([b.as_tuple() for b in pred], dtype=float)[None, :, :]
    dx = wrapped_dx_array(p[..., 0] + p[..., 2] / 2, g[..., 0] + g[..., 2] / 2, width)
    return g, p, dx


def centre_in_box(point: tuple[float, float], box: Box, width: float | None) -> bool:
    """True if ``point`` lies inside ``box`` (edges included), x taken across the seam."""
    px, py = point
    dx = wrapped_dx(px, box.x + box.w / 2.0, width)
    return abs(dx) <= box.w / 2.0 and box.y <= py <= box.y + box.h


def union_box(boxes: Sequence[Box], width: float | None) -> Box:
    """Smallest box covering ``boxes``, each first aligned to the first (seam-aware).

    Used to merge the two halves of a blob split by the seam: the left half at
    ``x = 0`` is aligned to the right half near ``x = W`` and the union starts there.
    """
    if not boxes:
        raise ValueError("union_box needs at least one box")
    ref = boxes[0]
    aligned = [ref] + [align_to(b, ref, width) for b in boxes[1:]]
    x0 = min(b.x for b in aligned)
    y0 = min(b.y for b in aligned)
    x1 = max(b.x + b.w for b in aligned)
    y1 = max(b.y + b.h for b in aligned)
    return Box(x0, y0, x1 - x0, y1 - y0).normalised(width)
