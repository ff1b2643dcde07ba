"""Horn–Schunck (1981) dense optical flow on whole images with ``cv2.filter2D``.

``docs/reconstructions.md#s3-horn-schunck-flow`` (OpenCV 5 has no Horn–Schunck). Gradients are the
HS 1981 averages of first differences over the 2x2x2 cube of the two frames; the flow is
iterated ``u = u_avg - I_x c``, ``v = v_avg - I_y c`` with
``c = (I_x u_avg + I_y v_avg + I_t) / (alpha^2 + I_x^2 + I_y^2)`` and the HS
neighbourhood average ``[[1/12, 1/6, 1/12], [1/6, 0, 1/6], [1/12, 1/6, 1/12]]``. This
module fixes ``alpha^2`` in the denominator (HS 1981; public implementations differ).
"""

from __future__ import annotations

import cv2
import numpy as np

_QUARTER = np.float32(0.25)
#: Kernels of the cube differences, anchored at the top-left pixel of each 2x2 cell.
_DX = np.array([[-1, 1], [-1, 1]], np.float32) * _QUARTER
_DY = np.array([[-1, -1], [1, 1]], np.float32) * _QUARTER
_SUM = np.ones((2, 2), np.float32) * _QUARTER
_AVERAGE = np.array([[1, 2, 1], [2, 0, 2], [1, 2, 1]], np.float32) / np.float32(12)
_ANCHOR = (0, 0)


def _filter(image: np.ndarray, kernel: np.ndarray, anchor=(-1, -1)) -> np.ndarray:
    return cv2.filter2D(image, cv2.CV_32F, kernel, anchor=anchor, borderType=cv2.BORDER_REPLICATE)


def hs_gradients(first: np.ndarray, second: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``I_x, I_y, I_t`` of HS 1981 Sec. 7 from two ``float32`` frames."""
    ix = _filter(first, _DX, _ANCHOR) + _filter(second, _DX, _ANCHOR)
    iy = _filter(first, _DY, _ANCHOR) + _filter(second, _DY, _ANCHOR)
    it = _filter(second, _SUM, _ANCHOR) - _filter(first, _SUM, _ANCHOR)
    return ix, iy, it


def horn_schunck(first: np.ndarray, second: np.ndarray, alpha: float = 1.0,
                 iterations: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Flow ``(u, v)`` from ``first`` to ``second`` (``float32`` images, any intensity scale).

    Parameters
    ----------
    first, second : ndarray
        Grayscale ``float32`` frames of equal shape.
    alpha : float
        Smoothness weight, in the units of the intensities (1 for [0, 1]).
    iterations : int
        Jacobi iterations from a zero flow (10 as MATLAB's ``vision.OpticalFlow``).
    """
    ix, iy, it = hs_gradients(first, second)
    denominator = np.float32(alpha) ** 2 + ix * ix + iy * iy
    u = np.zeros_like(first)
    v = np.zeros_like(first)
    for _ in range(iterations):
        u_avg = _filter(u, _AVERAGE)
        v_avg = _filter(v, _AVERAGE)
        c = (ix * u_avg + iy * v_avg + it) / denominator
        u = u_avg - ix * c
        v = v_avg - iy * c
    return u, v
