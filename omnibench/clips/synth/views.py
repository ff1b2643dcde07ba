"""Pixel rays of a camera image and their spatial index.

A :class:`RayView` holds the camera-frame unit ray of every pixel of one image — the
dual-fisheye frame (rays from :func:`omnibench.camera.dualfisheye.fisheye_directions`),
the ERP reference frame of the ground truth (rays from
:func:`omnibench.camera.erp.erp_to_direction`) or the frame of a single fisheye lens (rays
from :meth:`omnibench.camera.fisheye.FisheyeCamera.pixel_to_direction`, ``docs/fisheye.md``) — and buckets the pixels by ERP cell, so
that an actor is ray-traced only for the pixels inside its projected footprint
(:meth:`RayView.pixels_in`), never for the whole image.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numba import njit

from omnibench.camera.calibration import DualFisheyeCalibration
from omnibench.camera.dualfisheye import fisheye_directions
from omnibench.camera.erp import direction_to_erp, direction_to_lonlat, erp_to_direction
from omnibench.camera.fisheye import FisheyeCamera

CELL_PX = 16  # side of an index cell in reference-ERP pixels
_SAFE = 1e-6  # pixels: a cell counts as inside the limits only with this much to spare (rounding)


class RayView:
    """Rays of one image plus an ERP-cell index of its pixels.

    Parameters
    ----------
    dirs : ndarray, shape (H*W, 3)
        Camera-frame unit rays (rows of invalid pixels are ignored).
    valid : ndarray, shape (H*W,)
        Pixels that see the scene (inside an image circle).
    shape : tuple of int
        ``(H, W)`` of the image.
    index_size : tuple of int
        ``(W, H)`` of the ERP grid the cells are defined on.
    off_axis : ndarray, shape (H*W,), optional
        Angle of each ray from its lens's optical axis as a fraction of the rim angle (the
        vignetting of a single fisheye lens); None for the THETA and ERP views.
    """

    def __init__(self, dirs: np.ndarray, valid: np.ndarray, shape: tuple[int, int],
                 index_size: tuple[int, int], off_axis: np.ndarray | None = None) -> None:
        self.shape = shape
        self.off_axis = off_axis
        self.dirs = np.ascontiguousarray(dirs, np.float32)  # float32: half the memory traffic of ray math
        self.valid = valid
        self.index_size = index_size
        self.n_cols = -(-index_size[0] // CELL_PX)
        self.n_rows = -(-index_size[1] // CELL_PX)
        pixels = np.flatnonzero(valid)
        u, v = direction_to_erp(self.dirs[pixels], index_size)
        col = np.clip(np.floor((u + 0.5) / CELL_PX).astype(np.int64) % self.n_cols, 0, self.n_cols - 1)
        row = np.clip(np.floor((v + 0.5) / CELL_PX).astype(np.int64), 0, self.n_rows - 1)
        cell = row * self.n_cols + col
        order = np.argsort(cell, kind="stable")
        self.sorted_pixels = pixels[order]
        self.sorted_u = u[order].astype(np.float32)
        self.sorted_v = v[order].astype(np.float32)
        self.offsets = np.searchsorted(cell[order], np.arange(self.n_rows * self.n_cols + 1))

    @classmethod
    @lru_cache(maxsize=2)
    def fisheye(cls, calib: DualFisheyeCalibration, index_size: tuple[int, int]) -> RayView:
        """Rays of a dual-fisheye frame (both image circles; cached, treat as read-only)."""
        dirs, valid = fisheye_directions(calib)
        h, w = dirs.shape[:2]
        return cls(dirs.reshape(-1, 3), valid.reshape(-1), (h, w), index_size)

    @classmethod
    @lru_cache(maxsize=2)
    def single_fisheye(cls, camera: FisheyeCamera, index_size: tuple[int, int]) -> RayView:
        """Rays of a single fisheye lens's frame in its level frame (tilt and roll included; cached, read-only)."""
        w, h = camera.frame_size
        u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        dirs, inside = camera.pixel_to_direction(u, v)
        axis, _ = camera.pixel_to_direction(camera.cx, camera.cy)
        dirs = dirs.reshape(-1, 3)
        off_axis = np.arccos(np.clip(dirs @ axis, -1.0, 1.0)) / np.radians(camera.theta_max_deg)
        return cls(dirs, inside.reshape(-1), (h, w), index_size, off_axis.astype(np.float32))

    @classmethod
    @lru_cache(maxsize=2)
    def erp(cls, erp_size: tuple[int, int]) -> RayView:
        """Rays of an ERP image (every pixel valid; cached, treat as read-only)."""
        w, h = erp_size
        u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        dirs = erp_to_direction(u, v, erp_size).reshape(-1, 3)
        return cls(dirs, np.ones(w * h, bool), (h, w), erp_size)

    @property
    def size(self) -> int:
        """Number of pixels ``H*W``."""
        return self.shape[0] * self.shape[1]

    def pixels_in(self, cam_points: np.ndarray, around_foot: bool = False) -> np.ndarray:
        """Flat indices of the pixels whose rays can hit the convex hull of ``cam_points``.

        Parameters
        ----------
        cam_points : ndarray, shape (n, 3)
            Points in the camera frame (relative to the camera centre) sampling the object.
        around_foot : bool
            The object surrounds the camera's vertical axis: take every longitude.
        """
        pixels, _ = self.pixels_in_many(FootprintWindows(cam_points[None], np.array([around_foot]), self.index_size))
        return pixels

    def pixels_in_many(self, windows: FootprintWindows) -> tuple[np.ndarray, np.ndarray]:
        """Pixels of every object's footprint at once: flat indices and the object each belongs to.

        One compiled pass over the windows' cells (:func:`_footprint_pixels`); the result is
        grouped by object in increasing order, each object's pixels unique.
        """
        w = windows
        return _footprint_pixels(w.r0, w.r1, w.c0, w.c1, w.v_keep_lo, w.v_keep_hi, w.u_keep_lo, w.u_keep_span,
                                 w.u_limited, self.offsets, self.sorted_pixels, self.sorted_u, self.sorted_v,
                                 self.n_cols, float(self.index_size[0]))


@njit(cache=True, nogil=True, error_model="numpy")
def _footprint_pixels(r0, r1, c0, c1, v_lo, v_hi, u_lo, u_span, u_limited, offsets, sorted_pixels, sorted_u,
                      sorted_v, n_cols, width):
    """Pixels inside each object's window (cells row by row, columns ``c0..c1`` wrapping across the seam).

    A pixel of cell ``(row, col)`` has ``CELL_PX*row - 0.5 <= v <= CELL_PX*(row + 1) - 0.5`` (the
    same for ``u``): cells wholly inside the pixel-exact limits need no per-pixel test, cells
    wholly outside them hold no pixel of the footprint. Within a cell, pixels keep the index's
    order.
    """
    cap = 0
    for o in range(r0.shape[0]):  # first pass: room for every pixel of every cell not wholly outside
        for row in range(r0[o], r1[o] + 1):
            for c in range(c0[o], c1[o] + 1):
                col = c % n_cols
                if not _cell_outside(row, col, v_lo[o], v_hi[o], u_lo[o], u_span[o], u_limited[o], width):
                    cell = row * n_cols + col
                    cap += offsets[cell + 1] - offsets[cell]
    pixels = np.empty(cap, np.int64)
    owner = np.empty(cap, np.int64)
    m = 0
    for o in range(r0.shape[0]):
        for row in range(r0[o], r1[o] + 1):
            top = CELL_PX * row - 0.5
            for c in range(c0[o], c1[o] + 1):
                col = c % n_cols
                if _cell_outside(row, col, v_lo[o], v_hi[o], u_lo[o], u_span[o], u_limited[o], width):
                    continue
                rel0 = (CELL_PX * col - 0.5 - u_lo[o]) % width
                inside = top >= v_lo[o] and top + CELL_PX <= v_hi[o]
                inside = inside and (not u_limited[o] or (rel0 >= _SAFE and rel0 + CELL_PX <= u_span[o] - _SAFE))
                cell = row * n_cols + col
                for p in range(offsets[cell], offsets[cell + 1]):
                    if not inside:
                        v = np.float64(sorted_v[p])
                        if v < v_lo[o] or v > v_hi[o]:
                            continue
                        if u_limited[o] and (np.float64(sorted_u[p]) - u_lo[o]) % width > u_span[o]:
                            continue
                    pixels[m] = sorted_pixels[p]
                    owner[m] = o
                    m += 1
    return pixels[:m].copy(), owner[:m].copy()


@njit(cache=True, nogil=True, error_model="numpy")
def _cell_outside(row, col, v_lo, v_hi, u_lo, u_span, u_limited, width):
    """True when cell ``(row, col)`` holds no pixel within the window's limits."""
    top = CELL_PX * row - 0.5
    if top + CELL_PX < v_lo - _SAFE or top > v_hi + _SAFE:
        return True
    rel0 = (CELL_PX * col - 0.5 - u_lo) % width
    return u_limited and rel0 > u_span + _SAFE and rel0 + CELL_PX < width - _SAFE


class FootprintWindows:
    """Per-object search windows in the ERP cell grid, from sample points of each object.

    A window is a block of cells (rows ``r0..r1``, possibly wrapping columns ``c0..c1``)
    plus pixel-exact limits with a margin of 2 px + 8 % of the object's extent (edges of
    boxes bulge in ERP). Objects around the camera's vertical axis take every longitude
    and every row below their top.

    Parameters
    ----------
    cam_points : ndarray, shape (A, P, 3)
        ``P`` camera-frame sample points of each of ``A`` objects.
    around_foot : ndarray of bool, shape (A,)
        Objects that surround the camera's vertical axis.
    index_size : tuple of int
        ``(W, H)`` of the ERP grid the cells are defined on.
    """

    def __init__(self, cam_points: np.ndarray, around_foot: np.ndarray, index_size: tuple[int, int]) -> None:
        w, h = index_size
        n_cols, n_rows = -(-w // CELL_PX), -(-h // CELL_PX)
        self.count = len(cam_points)
        lon, lat = direction_to_lonlat(cam_points)
        rows_of = (np.pi / 2 - lat) / np.pi * h - 0.5
        v_lo, v_hi = rows_of.min(axis=1), rows_of.max(axis=1)
        self.r0 = np.maximum(np.floor((v_lo + 0.5) / CELL_PX).astype(np.int64) - 1, 0)
        self.r1 = np.minimum(np.floor((v_hi + 0.5) / CELL_PX).astype(np.int64) + 1, n_rows - 1)
        centre = np.arctan2(np.sin(lon).mean(axis=1), np.cos(lon).mean(axis=1))
        rel = (lon - centre[:, None] + np.pi) % (2 * np.pi) - np.pi
        u_lo = (centre + rel.min(axis=1) + np.pi) / (2 * np.pi) * w - 0.5
        u_hi = (centre + rel.max(axis=1) + np.pi) / (2 * np.pi) * w - 0.5
        self.c0 = np.floor((u_lo + 0.5) / CELL_PX).astype(np.int64) - 1
        self.c1 = np.floor((u_hi + 0.5) / CELL_PX).astype(np.int64) + 1
        every_column = around_foot | (self.c1 - self.c0 + 1 >= n_cols)
        self.r1[around_foot] = n_rows - 1
        self.c0[every_column], self.c1[every_column] = 0, n_cols - 1
        margin_v = 2.0 + 0.08 * (v_hi - v_lo)
        self.v_keep_lo, self.v_keep_hi = v_lo - margin_v, v_hi + margin_v
        margin_u = 2.0 + 0.08 * (u_hi - u_lo)
        self.u_limited = ~every_column
        self.u_keep_lo = u_lo - margin_u
        self.u_keep_span = (u_hi - u_lo) + 2 * margin_u


def box_points(lo: np.ndarray | tuple[float, float, float], hi: np.ndarray | tuple[float, float, float],
               n: int = 7) -> np.ndarray:
    """A ``n×n×n`` grid of points spanning the box ``[lo, hi]`` (footprint samples; edges bulge in ERP)."""
    axes = [np.linspace(a, b, n) for a, b in zip(lo, hi, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    return grid.reshape(-1, 3)


def rotate(dirs: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """``dirs @ rotation.T`` for ``(N, 3)`` rays, as three fused multiply-adds.

    Written out instead of a BLAS matrix product, which is slow on a machine whose cores
    are shared (BLAS thread start-up and contention dominate a 3×3 product).
    """
    r = np.asarray(rotation, dirs.dtype)
    x, y, z = dirs[:, 0:1], dirs[:, 1:2], dirs[:, 2:3]
    return x * r[:, 0] + y * r[:, 1] + z * r[:, 2]


def dot3(vectors: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Row-wise dot product of ``(N, 3)`` vectors with one 3-vector (no BLAS call)."""
    return vectors[:, 0] * v[0] + vectors[:, 1] * v[1] + vectors[:, 2] * v[2]
