"""Pixel rays of a camera image and their spatial index (issue 4 "Renderer").

A :class:`RayView` holds the camera-frame unit ray of every pixel of one image — the
dual-fisheye frame (rays from :func:`omnibench.camera.dualfisheye.fisheye_directions`)
or the ERP reference frame of the ground truth (rays from
:func:`omnibench.camera.erp.erp_to_direction`) — and buckets the pixels by ERP cell, so
that an actor is ray-traced only for the pixels inside its projected footprint
(:meth:`RayView.pixels_in`), never for the whole image.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from omnibench.camera.calibration import DualFisheyeCalibration
from omnibench.camera.dualfisheye import fisheye_directions
from omnibench.camera.erp import direction_to_erp, direction_to_lonlat, erp_to_direction

CELL_PX = 16  # side of an index cell in reference-ERP pixels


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
    """

    def __init__(self, dirs: np.ndarray, valid: np.ndarray, shape: tuple[int, int],
                 index_size: tuple[int, int]) -> None:
        self.shape = shape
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
        lon, lat = direction_to_lonlat(cam_points)
        w, h = self.index_size
        rows_of = (np.pi / 2 - lat) / np.pi * h - 0.5
        r0 = max(int(np.floor((rows_of.min() + 0.5) / CELL_PX)) - 1, 0)
        r1 = min(int(np.floor((rows_of.max() + 0.5) / CELL_PX)) + 1, self.n_rows - 1)
        if around_foot:
            r1 = self.n_rows - 1
            c0, c1 = 0, self.n_cols - 1
        else:
            centre = float(np.arctan2(np.sin(lon).mean(), np.cos(lon).mean()))
            rel = (lon - centre + np.pi) % (2 * np.pi) - np.pi
            u_lo = (centre + rel.min() + np.pi) / (2 * np.pi) * w - 0.5
            u_hi = (centre + rel.max() + np.pi) / (2 * np.pi) * w - 0.5
            c0 = int(np.floor((u_lo + 0.5) / CELL_PX)) - 1
            c1 = int(np.floor((u_hi + 0.5) / CELL_PX)) + 1
            if c1 - c0 + 1 >= self.n_cols:
                c0, c1 = 0, self.n_cols - 1
        base = np.arange(r0, r1 + 1) * self.n_cols
        starts = np.concatenate([self.offsets[base + a] for a, _ in _column_runs(c0, c1, self.n_cols)])
        ends = np.concatenate([self.offsets[base + b + 1] for _, b in _column_runs(c0, c1, self.n_cols)])
        lengths = ends - starts
        total = int(lengths.sum())
        if total == 0:
            return np.empty(0, np.int64)
        # positions in the cell-sorted arrays of every pixel of every (row, column-run) span
        pos = np.arange(total) + np.repeat(starts - (np.cumsum(lengths) - lengths), lengths)
        v = self.sorted_v[pos]
        v_lo, v_hi = rows_of.min(), rows_of.max()
        margin_v = 2.0 + 0.08 * (v_hi - v_lo)
        keep = (v >= v_lo - margin_v) & (v <= v_hi + margin_v)
        if not around_foot and c1 - c0 + 1 < self.n_cols:
            u = self.sorted_u[pos]
            margin_u = 2.0 + 0.08 * (u_hi - u_lo)
            rel_u = (u - (u_lo - margin_u)) % w
            keep &= rel_u <= (u_hi - u_lo) + 2 * margin_u
        return self.sorted_pixels[pos[keep]]


def _column_runs(c0: int, c1: int, n: int) -> list[tuple[int, int]]:
    """Split the (possibly wrapping) cell-column range ``c0..c1`` into runs inside ``[0, n)``."""
    if c0 >= 0 and c1 < n:
        return [(c0, c1)]
    if c0 < 0:
        return [(c0 % n, n - 1), (0, c1)]
    return [(c0, n - 1), (0, c1 % n)]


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
