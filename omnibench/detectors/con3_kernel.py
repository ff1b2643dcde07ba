"""Compiled frame step of Con3-R's ``mean`` group background: foreground test and group update in one loop.

``docs/reconstructions.md#con3-r``. Per pixel and channel, the background is the mean of the
last ``N`` frames, ``B_c = float32(S_c) * float32(1 / n)`` with ``S_c`` the integer sum of the
group (``n = min(frames seen, N)``), and the pixel is foreground iff
``max_c |float32(I_c) - B_c| > delta``; then the frame replaces the oldest one of the group
(``S_c -= ring[slot]_c`` once the group is full, ``ring[slot] = I``, ``S_c += I_c``).
:func:`mean_step` does both in one pass over the pixels with the same float32 operations in
the same order as the whole-image numpy/OpenCV formulation (kept in the test as the reference),
so its masks are byte-identical (numba's strict IEEE mode: no fused multiply-add;
``tests/detectors/test_con3_kernel.py``). It reads the frame once instead of the eight
whole-image passes and temporaries of that version.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_JIT = {"cache": True, "nogil": True, "error_model": "numpy", "boundscheck": False}


@njit(**_JIT)
def mean_step(pixels, ring, total, count, scale, delta, mask):  # pragma: no cover - compiled
    """One frame of the ``mean`` model, in place.

    Parameters
    ----------
    pixels : ndarray
        ``uint8`` ``(P, C)``: the frame's pixels in row-major order.
    ring : ndarray
        ``uint8`` ``(N, P, C)``: the group's frames; slot ``count % N`` is replaced.
    total : ndarray
        ``int32`` ``(P, C)``: the sum of the group's frames, updated.
    count : int
        Frames seen before this one (0: no background yet, the mask is empty).
    scale : float32
        ``float32(1 / min(count, N))`` (unused while ``count == 0``).
    delta : float32
        The sensitivity.
    mask : ndarray
        ``uint8`` ``(P,)``, written: 255 foreground, 0 background.
    """
    group = ring.shape[0]
    slot = count % group
    full = count >= group
    frame_ring = ring[slot]
    n_pixels, channels = pixels.shape
    for p in range(n_pixels):
        foreground = False
        for c in range(channels):
            value = pixels[p, c]
            s = total[p, c]
            if count > 0:
                diff = abs(np.float32(value) - np.float32(s) * scale)
                if diff > delta:
                    foreground = True
            if full:
                s -= frame_ring[p, c]
            frame_ring[p, c] = value
            total[p, c] = s + value
        mask[p] = 255 if foreground else 0
