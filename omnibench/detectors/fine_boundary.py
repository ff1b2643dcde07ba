"""[S1] fine boundary (Alg. 3, truncated in [S1]; RECON): filled block regions refined to pixels.

``docs/reconstructions.md#s1-block-motion`` step 5. Each filled closed curve of boundary blocks
(:func:`omnibench.detectors.motion_boundary.closed_regions`) is one candidate object.
Its motion ``v_in`` is the median vector of its blocks that move relative to the
background motion ``v_out`` (the median vector of all blocks outside the regions:
zero for a still camera); a region with no such block is not a moving object and is
dropped. Blocks inside a region whose motion is linear (not possible boundary blocks,
[S1] Proposition 1) are foreground; each pixel of the other blocks of a region (its
rim, i.e. the closed curve itself, and its possible boundary blocks: where [S1]'s
"detail boundary" lies) is assigned to whichever motion explains it better by a
margin, i.e. is foreground iff
``box(|G_t(x) - G_{t-1}(x - v_in)|) + margin < box(|G_t(x) - G_{t-1}(x - v_out)|)``.

Modes: ``blocks`` (the above, as ``docs/reconstructions.md#s1-block-motion`` suggests); ``dense`` (the inside
candidate is the bilinear dense field of [S1] Sec. II, "this refined dense motion field
is used to define detail boundaries in each boundary block"); ``none`` (the filled
blocks as is).
"""

from __future__ import annotations

from typing import Literal

import cv2
import numpy as np

from omnibench.detectors.block_motion import PaddedFrame, dense_field, dense_residual, residual
from omnibench.detectors.motion_boundary import seam_column

FineBoundary = Literal["blocks", "dense", "none"]

_RIM_KERNEL = np.ones((3, 3), np.uint8)


def _rim(region: np.ndarray, periodic: bool) -> np.ndarray:
    """Blocks of ``region`` with an 8-neighbour outside it (the grid's edge counts as outside)."""
    pad = 1 if periodic else 0
    grid = np.concatenate([region[:, -1:], region, region[:, :1]], axis=1) if pad else region
    eroded = cv2.erode(grid, _RIM_KERNEL, borderType=cv2.BORDER_CONSTANT, borderValue=0)
    eroded = eroded[:, pad:eroded.shape[1] - pad]
    return (region > 0) & (eroded == 0)


def _to_pixels(blocks: np.ndarray, block: int, shape: tuple[int, int]) -> np.ndarray:
    """Block-grid map -> pixel map of ``shape`` (pixels past the last whole block stay 0)."""
    pixels = np.zeros(shape, blocks.dtype)
    up = np.repeat(np.repeat(blocks, block, axis=0), block, axis=1)
    pixels[:up.shape[0], :up.shape[1]] = up
    return pixels


def _median_vector(vectors: np.ndarray) -> np.ndarray:
    return np.rint(np.median(vectors, axis=0)).astype(np.int32) if len(vectors) else np.zeros(2, np.int32)


def fine_boundary(regions: np.ndarray, possible: np.ndarray, vectors: np.ndarray, previous: PaddedFrame,
                  current: np.ndarray,
                  block: int, mode: FineBoundary = "blocks", window: int = 5, margin: float = 1.0,
                  still_px: float = 0.5,
                  periodic: bool = False) -> np.ndarray:
    """Pixel foreground mask of the filled block regions (``docs/reconstructions.md#s1-block-motion``, RECON).

    Parameters
    ----------
    regions : ndarray
        ``uint8`` block grid, 255 inside a filled closed curve.
    possible : ndarray
        ``bool`` grid of the possible boundary blocks (Alg. 1 steps 1–2); those inside a
        region are refined like its rim, the others (linear motion, [S1] Proposition 1)
        are taken whole.
    vectors : ndarray
        ``(rows, cols, 2)`` block vectors of the same grid.
    previous : PaddedFrame
        ``G_{t-1}``, padded by the search range.
    current : ndarray
        ``G_t``, ``uint8`` grayscale.
    block : int
        Block side ``b``.
    mode : {"blocks", "dense", "none"}
        Pixel refinement of the rim and possible boundary blocks (module docstring).
    window : int
        Side of the box filter on the absolute residuals.
    margin : float
        Mean absolute difference per pixel by which the inside motion must explain a
        pixel better than the outside motion (RECON; the detector passes its ``zero_bias``).
    still_px : float
        A block moves when its vector differs from ``v_out`` by at least this.
    periodic : bool
        The grid wraps in x (ERP whose width is a multiple of ``b``).

    Returns
    -------
    ndarray
        ``uint8`` ``H x W`` mask in ``{0, 255}``.
    """
    shape = current.shape
    if not regions.any():
        return np.zeros(shape, np.uint8)
    shift = seam_column(regions > 0) if periodic else 0      # label an object across the seam as one
    count, labels = cv2.connectedComponents(np.roll(regions, -shift, axis=1), connectivity=8)
    labels = np.roll(labels, shift, axis=1)
    v_out = _median_vector(vectors[regions == 0])
    moving = np.hypot(*(vectors - v_out).transpose(2, 0, 1)) >= still_px
    kept = np.zeros_like(regions)
    v_in = np.zeros(vectors.shape, np.int32)
    for label in range(1, count):
        region = labels == label
        movers = region & moving
        if movers.any():
            kept[region] = 255
            v_in[region] = _median_vector(vectors[movers])
    if mode == "none":
        return _to_pixels(kept, block, shape)
    refined = _rim(kept, periodic) | ((kept > 0) & possible)
    mask = _to_pixels(np.where(refined, 0, kept).astype(np.uint8), block, shape)
    refined_pixels = _to_pixels(refined, block, shape)
    if not refined_pixels.any():
        return mask
    outside = residual(previous, current, tuple(v_out), window)
    if mode == "dense":
        inside = dense_residual(previous, current, dense_field(vectors, block, shape[::-1], periodic), window)
        mask[refined_pixels & (inside + margin < outside)] = 255
        return mask
    for vector in np.unique(v_in[refined], axis=0):
        here = _to_pixels(refined & np.all(v_in == vector, axis=2), block, shape)
        ys, xs = np.nonzero(here.any(axis=1))[0], np.nonzero(here.any(axis=0))[0]
        rows, cols = slice(ys[0], ys[-1] + 1), slice(xs[0], xs[-1] + 1)
        inside = residual(previous, current, tuple(vector), window, rows, cols)
        mask[rows, cols][here[rows, cols] & (inside + margin < outside[rows, cols])] = 255
    return mask
