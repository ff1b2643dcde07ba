"""Full-search block motion estimation (SAD), its dense field and motion-compensated residuals.

``docs/reconstructions.md#s1-block-motion``, [S1] Sec. II ("block-based motion estimation
is used to obtain the coarse motion vectors ... the central pixel of the block is
regarded as the key point"; "linear interpolation is used to make the coarse motion
field a dense motion field"). OpenCV 5 has no block matcher, so the search is numpy,
vectorised over the ``(2s + 1)^2`` candidate offsets: one whole-image ``cv2.absdiff``
and one reshape-sum per offset.

Convention: the vector ``v = (dx, dy)`` of a block is the displacement from frame
``t - 1`` to frame ``t``, i.e. ``G_t(x) ~ G_{t-1}(x - v)``. ERP images wrap in x; every
image is edge-replicated in y (and in x when it is not periodic).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from omnibench.errors import OmnibenchError


def search_offsets(search_range: int) -> np.ndarray:
    """The ``(2s + 1)^2`` candidate vectors ``(dx, dy)``, nearest to zero first.

    Sorted by length, then by angle, so that the first minimum found breaks a tie
    towards the smaller motion (and zero motion comes first).
    """
    d = np.arange(-search_range, search_range + 1)
    dx, dy = (a.ravel() for a in np.meshgrid(d, d))
    order = np.lexsort((np.arctan2(dy, dx), dx * dx + dy * dy))
    return np.stack([dx[order], dy[order]], axis=1)


@dataclass(frozen=True)
class PaddedFrame:
    """``G_{t-1}`` padded by ``s`` on every side, so that any shift ``|d| <= s`` is a view.

    Parameters
    ----------
    image : ndarray
        Padded ``uint8`` grayscale image, ``(H + 2s) x (W + 2s)``.
    margin : int
        ``s``.
    """

    image: np.ndarray
    margin: int

    @classmethod
    def of(cls, gray: np.ndarray, margin: int, periodic: bool) -> PaddedFrame:
        """Pad ``gray``: wrapped in x when ``periodic`` (ERP seam), replicated otherwise."""
        rows = np.pad(gray, ((margin, margin), (0, 0)), mode="edge")
        padded = np.pad(rows, ((0, 0), (margin, margin)), mode="wrap" if periodic else "edge")
        return cls(np.ascontiguousarray(padded), margin)

    def shifted(self, dx: int, dy: int, shape: tuple[int, int]) -> np.ndarray:
        """The view ``G_{t-1}(x - v)`` for ``v = (dx, dy)`` over an image of ``shape``."""
        height, width = shape
        top, left = self.margin - dy, self.margin - dx
        return self.image[top:top + height, left:left + width]


def block_sums(image: np.ndarray, block: int) -> np.ndarray:
    """Sum of each ``block x block`` tile of a ``uint8`` image (exact; ``H``, ``W`` multiples of ``block``)."""
    height, width = image.shape
    dtype = np.uint16 if block * block * 255 < 2**16 else np.uint32
    rows = image.reshape(height // block, block, width).sum(axis=1, dtype=dtype)
    return rows.reshape(height // block, width // block, block).sum(axis=2, dtype=dtype)


def block_motion(previous: np.ndarray, current: np.ndarray, block: int = 16, search_range: int = 7,
                 periodic: bool = False, zero_bias: float = 0.0) -> np.ndarray:
    """Full-search SAD block motion vectors from ``previous`` to ``current`` ([S1] Sec. II).

    Parameters
    ----------
    previous, current : ndarray
        ``uint8`` grayscale frames ``G_{t-1}``, ``G_t`` of equal shape. Only the
        ``floor(H / b) x floor(W / b)`` whole blocks from the top-left are matched.
    block : int
        ``b``: block side in pixels (RECON 16, the MPEG macroblock).
    search_range : int
        ``s``: full search over ``|dx|, |dy| <= s`` (default 7).
    periodic : bool
        Wrap the search in x (ERP).
    zero_bias : float
        RECON: mean absolute difference per pixel by which a non-zero vector must beat
        zero motion to be chosen (codec-style zero-vector preference; keeps flat,
        noisy blocks of a static scene at ``v = 0``). 0 = plain argmin.

    Returns
    -------
    ndarray
        ``int32`` array ``(H/b, W/b, 2)`` of ``(dx, dy)`` per block, ``G_t(x) ~ G_{t-1}(x - v)``.
    """
    if previous.shape != current.shape or current.dtype != np.uint8 or current.ndim != 2:
        raise OmnibenchError("block_motion", f"need two uint8 grayscale frames of one shape, got "
                                             f"{previous.dtype}{previous.shape} and {current.dtype}{current.shape}")
    padded = PaddedFrame.of(previous, search_range, periodic)
    return match_blocks(padded, current, block, zero_bias)


def match_blocks(previous: PaddedFrame, current: np.ndarray, block: int, zero_bias: float = 0.0) -> np.ndarray:
    """:func:`block_motion` on an already padded ``G_{t-1}``; the search range is its margin."""
    rows, cols = current.shape[0] // block, current.shape[1] // block
    if rows == 0 or cols == 0:
        raise OmnibenchError("block_motion", f"image {current.shape[1]}x{current.shape[0]} smaller than a block ({block})")
    shape = (rows * block, cols * block)
    current = current[:shape[0], :shape[1]]
    offsets = search_offsets(previous.margin)
    best = block_sums(cv2.absdiff(current, previous.shifted(0, 0, shape)), block).astype(np.float32)
    best -= np.float32(zero_bias * block * block)   # zero motion is offsets[0]
    best_index = np.zeros((rows, cols), np.intp)
    for k in range(1, len(offsets)):
        dx, dy = offsets[k]
        sad = block_sums(cv2.absdiff(current, previous.shifted(dx, dy, shape)), block)
        better = sad < best
        best[better] = sad[better]
        best_index[better] = k
    return offsets[best_index].astype(np.int32)


def dense_field(vectors: np.ndarray, block: int, image_size: tuple[int, int], periodic: bool = False) -> np.ndarray:
    """Bilinear interpolation of block-centre vectors to every pixel ([S1] Sec. II; ``docs/reconstructions.md#s1-block-motion``).

    Each block's vector sits at its centre pixel ``(b/2 - 0.5 + i b)``; between
    centres the field is linear, beyond the outer centres constant, and on an ERP
    image it interpolates across the seam.

    Returns
    -------
    ndarray
        ``float32`` ``(H, W, 2)`` field of ``(dx, dy)`` for an image of ``image_size = (W, H)``.
    """
    width, height = image_size
    grid = vectors.astype(np.float32)
    pad = 1 if periodic else 0
    if pad:
        grid = np.concatenate([grid[:, -1:], grid, grid[:, :1]], axis=1)
    rows, cols = grid.shape[:2]
    field = cv2.resize(grid, (cols * block, rows * block), interpolation=cv2.INTER_LINEAR)
    field = field[:, pad * block:pad * block + (cols - 2 * pad) * block]
    out = np.empty((height, width, 2), np.float32)
    h, w = min(height, field.shape[0]), min(width, field.shape[1])
    out[:h, :w] = field[:h, :w]
    out[h:, :w] = field[h - 1:h, :w]            # pixels past the last whole block: nearest centre
    out[:, w:] = out[:, w - 1:w]
    return out


def residual(previous: PaddedFrame, current: np.ndarray, vector: tuple[int, int], window: int,
             rows: slice = slice(None), cols: slice = slice(None)) -> np.ndarray:
    """``box_window(|G_t(x) - G_{t-1}(x - v)|)`` for one integer vector ``v`` (``float32``).

    ``rows`` and ``cols`` restrict it to a rectangle of the image (the box filter
    replicates that rectangle's border).
    """
    shifted = previous.shifted(int(vector[0]), int(vector[1]), current.shape)
    diff = cv2.absdiff(current[rows, cols], shifted[rows, cols])
    return cv2.blur(diff.astype(np.float32), (window, window), borderType=cv2.BORDER_REPLICATE)


def dense_residual(previous: PaddedFrame, current: np.ndarray, field: np.ndarray, window: int) -> np.ndarray:
    """``box_window(|G_t(x) - G_{t-1}(x - v(x))|)`` for a dense field with ``|v| <= s`` (bilinear sampling)."""
    height, width = current.shape
    m = np.float32(previous.margin)
    xs, ys = np.meshgrid(np.arange(width, dtype=np.float32) + m, np.arange(height, dtype=np.float32) + m)
    warped = cv2.remap(previous.image, xs - field[..., 0], ys - field[..., 1], cv2.INTER_LINEAR,
                       borderMode=cv2.BORDER_REPLICATE)
    return cv2.blur(cv2.absdiff(current, warped).astype(np.float32), (window, window),
                    borderType=cv2.BORDER_REPLICATE)
