"""[S1] Alg. 1 and 2 on the block grid: boundary blocks of the motion field and their closed curves.

``docs/reconstructions.md#s1-block-motion``–3. [S1] Proposition 1: inside one rigid moving
object the motion vectors of collinear critical points (block centres) interpolate
linearly, so a block whose vector breaks ``2 v_P2 = v_P1 + v_P3`` along a row or a
column *might* contain an object boundary; a verification on runs of six critical
points then keeps the boundary blocks, and Alg. 2 traces them (8-connected chain code
from the top-left) into closed curves, here ``cv2.findContours(RETR_EXTERNAL,
CHAIN_APPROX_NONE)`` on the block map, filled.

All functions take a block grid ``(rows, cols, ...)``; ``periodic`` grids (ERP) wrap
along the columns, others have no neighbours beyond their edges (a test that needs a
missing critical point is not made).
"""

from __future__ import annotations

from typing import Literal

import cv2
import numpy as np

from omnibench.errors import OmnibenchError

#: Verification rules of Alg. 1 step 3 (``docs/reconstructions.md#s1-block-motion``).
Verification = Literal["as_written", "symmetric", "none"]


def _neighbour(grid: np.ndarray, offset: int, axis: int, periodic: bool, fill) -> np.ndarray:
    """``out[i] = grid[i + offset]`` along ``axis`` (wrapped, or ``fill`` past the edge)."""
    if periodic:
        return np.roll(grid, -offset, axis=axis)
    out = np.full_like(grid, fill)
    n = grid.shape[axis]
    if abs(offset) >= n:
        return out
    src = [slice(None)] * grid.ndim
    dst = [slice(None)] * grid.ndim
    src[axis] = slice(max(offset, 0), n + min(offset, 0))
    dst[axis] = slice(max(-offset, 0), n - max(offset, 0))
    out[tuple(dst)] = grid[tuple(src)]
    return out


def _has_neighbours(shape: tuple[int, int], offsets: range, axis: int, periodic: bool) -> np.ndarray:
    """True where every critical point ``i + k`` (``k`` in ``offsets``) exists along ``axis``."""
    every = np.ones(shape, bool)
    if periodic:
        return every
    inside = every.copy()
    for k in offsets:
        inside &= _neighbour(every, k, axis, False, False)
    return inside


def possible_boundary_blocks(vectors: np.ndarray, epsilon: float = 1.0, still_px: float = 0.5,
                             periodic: bool = False) -> np.ndarray:
    """Alg. 1 steps 1–2: blocks where the field is not linear along a row or a column.

    ``P2`` is a possible boundary iff ``||2 v_P2 - v_P1 - v_P3|| > epsilon`` for its
    left/right or its upper/lower neighbours (union of the two scans). [S1] writes
    ``!=``; ``epsilon`` (RECON 1.0 px) tolerates noisy vectors. Zero-motion suppression
    (RECON): a triple whose three vectors are all shorter than ``still_px`` is static
    background and marks nothing.

    Parameters
    ----------
    vectors : ndarray
        ``(rows, cols, 2)`` block vectors.
    epsilon : float
        Tolerance on the second difference, pixels.
    still_px : float
        Vectors shorter than this count as no motion.
    periodic : bool
        Columns wrap (ERP).

    Returns
    -------
    ndarray
        ``bool`` ``(rows, cols)``.
    """
    v = vectors.astype(np.float32)
    moving = np.hypot(v[..., 0], v[..., 1]) >= still_px
    possible = np.zeros(v.shape[:2], bool)
    for axis, wraps in ((1, periodic), (0, False)):
        before = _neighbour(v, -1, axis, wraps, 0)
        after = _neighbour(v, 1, axis, wraps, 0)
        second = 2 * v - before - after
        broken = np.hypot(second[..., 0], second[..., 1]) > epsilon
        any_moving = moving | _neighbour(moving, -1, axis, wraps, False) | _neighbour(moving, 1, axis, wraps, False)
        possible |= broken & any_moving & _has_neighbours(possible.shape, range(-1, 2), axis, wraps)
    return possible


def verified_boundary_blocks(possible: np.ndarray, rule: Verification = "as_written",
                             periodic: bool = False) -> np.ndarray:
    """Alg. 1 step 3: the boundary blocks among the possible ones (rows and columns, union).

    ``as_written`` ([S1]): on six consecutive critical points ``P1..P6`` of a row or a
    column, ``P3, P4, P5`` possible and ``P1, P2, P6`` not -> ``P4`` is a boundary
    block. ``symmetric`` (``docs/reconstructions.md#s1-block-motion``: the written rule is asymmetric): ``P1, P2, P6,
    P7`` not, i.e. two non-possible points on both sides of the run of three.
    ``none``: every possible block is a boundary block (no verification).

    Returns
    -------
    ndarray
        ``bool`` ``(rows, cols)``.
    """
    if rule not in ("as_written", "symmetric", "none"):
        raise OmnibenchError("verification", f"unknown rule {rule!r} (as_written, symmetric or none)")
    if rule == "none":
        return possible.copy()
    last = 3 if rule == "symmetric" else 2
    boundary = np.zeros_like(possible)
    for axis, wraps in ((1, periodic), (0, False)):
        def at(k: int, wraps: bool = wraps, axis: int = axis) -> np.ndarray:
            return _neighbour(possible, k, axis, wraps, False)

        run = possible & at(-1) & at(1)
        clear = ~at(-3) & ~at(-2)
        for k in range(2, last + 1):
            clear &= ~at(k)
        boundary |= run & clear & _has_neighbours(possible.shape, range(-3, last + 1), axis, wraps)
    return boundary


def seam_column(blocks: np.ndarray) -> int:
    """A column to place at the left edge so that no closed curve is cut by the seam (0 if none free)."""
    empty = np.flatnonzero(~blocks.any(axis=0))
    return int(empty[0]) if empty.size else 0


def closed_regions(boundary: np.ndarray, periodic: bool = False) -> np.ndarray:
    """Alg. 2: the closed curves of the boundary blocks, filled (``docs/reconstructions.md#s1-block-motion``).

    8-connected outer curves of the boundary-block map (``RETR_EXTERNAL``, every block
    kept), each filled with its interior. On a periodic grid the map is first rotated
    so that a column without boundary blocks is at the seam, then rotated back, so an
    object across the seam is closed as one curve.

    Returns
    -------
    ndarray
        ``uint8`` ``(rows, cols)`` in ``{0, 255}``.
    """
    shift = seam_column(boundary) if periodic else 0
    blocks = np.roll(boundary, -shift, axis=1).astype(np.uint8) * 255
    contours, _ = cv2.findContours(blocks, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    filled = np.zeros_like(blocks)
    cv2.drawContours(filled, contours, -1, 255, thickness=cv2.FILLED)
    return np.roll(filled, shift, axis=1)
