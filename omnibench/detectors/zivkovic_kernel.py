"""Compiled per-pixel update of Zivkovic's adaptive GMM, the same arithmetic as OpenCV's MOG2.

[P] refs [46], [47]; ``docs/gmm.md``. One call of :func:`update` runs one frame
of the recursive update of Zivkovic & van der Heijden (2006) over every pixel, in the
order, precision and with the quirks of ``cv::BackgroundSubtractorMOG2`` (OpenCV 5,
``modules/video/src/bgfg_gaussmix2.cpp``, CPU path), so that its masks equal OpenCV's:

* modes are visited in stored order (kept sorted by weight, heaviest first); every
  weight decays, ``w <- (1 - alpha) w - alpha c_T``; the *first* mode with
  ``d² < Tg·var`` owns the sample (``w += alpha``; ``mean -= (alpha/w) d``;
  ``var += (alpha/w)(d² - var)`` clamped to ``[varMin, varMax]``) and bubbles up past the
  lighter modes before it; the later modes only decay;
* the pixel is background iff some mode visited while the cumulative weight of the
  modes before it (this frame's, decayed, not yet renormalised) is ``< TB`` has
  ``d² < Tb·var``;
* a mode whose decayed weight falls below ``alpha c_T`` is set to weight 0 and the
  mode count drops by one *during* the visit (so the last mode is then not visited:
  OpenCV's loop bound shrinks; reproduced, RECON: Zivkovic's paper removes exactly
  the negative-weight component);
* weights are renormalised to sum 1; with no owner and ``alpha > 0`` a mode with mean
  ``x``, variance ``varInit`` and weight ``alpha`` (1 for the first mode) is appended,
  or replaces the last one when all ``K`` are used, the others scaled by ``1 - alpha``,
  and it bubbles up past the modes not heavier than ``alpha``;
* shadow test (Prati et al. 2003, OpenCV's form, not in [46]/[47]): over the modes in
  order until their cumulative weight exceeds ``TB``, a pixel ``x`` is shadow if
  ``tau <= a = x·m / m·m <= 1`` and ``|a m - x|² < Tb var a²`` for one of them.

The distance is summed over channels against one isotropic variance per mode ([P]
Eq. 7). Everything is float32 with float32 constants and no fused multiply-add
(numba's default strict IEEE mode), in OpenCV's order of operations. State is
structure of arrays: ``weight``, ``variance`` ``(K, P)`` and ``mean`` ``(K, C, P)``
planes (one plane per mode and channel), with ``P`` pixels in row-major order, and
``used`` ``(P,)`` the number of modes of each pixel. The image is the flat ``(P C,)``
array of the interleaved samples (OpenCV's own layout, no copy).

Speed (``docs/gmm.md``): most pixels of a scene have one mode that explains the new sample.
For them the update above reduces to a few branch-free operations on the first plane
of each array, which :func:`_one_mode_colour` / :func:`_one_mode_grey` run over a
block of pixels as one branch-free loop (selects instead of branches, the same IEEE
operations in the same order, so the results do not change). With the mean planes
contiguous per channel and the samples read from the flat image (stride ``C``), LLVM
vectorises both loops (8 pixels per AVX2 instruction). Such a pixel's weight is 1 or
:data:`BELOW_ONE` (:func:`_single_mode_steps`), so its update needs no division. The other
pixels of the block then take the full update (:func:`_full_updates`), in one call per
block that has any: numba reference-counts every array argument at every call, which
cost more than the update itself when it was called once per pixel. Compiled on first
use and cached on disk by numba (``cache=True``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

_F32 = np.float32
_ZERO, _ONE = _F32(0.0), _F32(1.0)
#: The float32 just below 1: with 1.0 the only value of a renormalised single weight ``w * (1 / w)``.
BELOW_ONE = np.nextafter(_ONE, _ZERO)
FOREGROUND, BACKGROUND = np.uint8(255), np.uint8(0)
_JIT = {"cache": True, "nogil": True, "error_model": "numpy", "boundscheck": False}
#: Pixels per block of the one-mode pass (its arrays stay in the L1/L2 caches for the full update).
BLOCK = 2048


@njit(**_JIT)
def _is_shadow(image, p, nmodes, weight, variance, mean, tb, big_tb, tau):
    """OpenCV's ``detectShadowGMM`` for pixel ``p`` of the flat ``image`` ``(P C,)``."""
    channels = mean.shape[1]
    total = _ZERO
    for m in range(nmodes):
        num = _ZERO
        den = _ZERO
        for c in range(channels):
            mc = mean[m, c, p]
            num += _F32(image[channels * p + c]) * mc
            den += mc * mc
        if den == _ZERO:
            return False
        if num <= den and num >= tau * den:
            a = num / den
            dist2a = _ZERO
            for c in range(channels):
                dd = a * mean[m, c, p] - _F32(image[channels * p + c])
                dist2a += dd * dd
            if dist2a < tb * variance[m, p] * a * a:
                return True
        total += weight[m, p]
        if total > big_tb:
            return False
    return False


@njit(**_JIT)
def _one_mode_colour(image, w0, v0, m0, m1, m2, used, mask, full, steps, prune, tb, tg, var_min, var_max,
                     first_is_background):
    """The update of the pixels of a block whose one mode owns the sample (3 channels, branch-free).

    Arguments are the block's views: ``image`` ``(3 n,)`` (interleaved samples), the
    first planes ``w0``, ``v0`` and ``m0``, ``m1``, ``m2`` (mean of channels 0, 1, 2),
    ``used``, ``mask`` and ``full`` ``(n,)``. Pixels with one mode and ``d² < Tg var``
    (and a weight that survives pruning) are updated exactly as the full update would
    (one mode: total weight = own weight, renormalised ``w (1 / w)``) and get their
    mask; every other pixel is left as it was and marked ``full[i] = 1``. ``steps`` are the
    frame's :func:`_single_mode_steps`.
    """
    w_one, k_one, n_one, w_below, k_below, n_below = steps
    for i in range(used.shape[0]):
        x0, x1, x2 = _F32(image[3 * i]), _F32(image[3 * i + 1]), _F32(image[3 * i + 2])
        w_old, var = w0[i], v0[i]
        a0, a1, a2 = m0[i], m1[i], m2[i]
        d0, d1, d2 = a0 - x0, a1 - x1, a2 - x2
        dist2 = d0 * d0 + d1 * d1 + d2 * d2
        one = w_old == _ONE
        w = w_one if one else w_below
        k = k_one if one else k_below
        var_new = min(max(var + k * (dist2 - var), var_min), var_max)
        owned = (used[i] == 1) & (one | (w_old == BELOW_ONE)) & (dist2 < tg * var) & (w >= -prune)
        w0[i] = (n_one if one else n_below) if owned else w_old
        v0[i] = var_new if owned else var
        m0[i] = a0 - k * d0 if owned else a0
        m1[i] = a1 - k * d1 if owned else a1
        m2[i] = a2 - k * d2 if owned else a2
        mask[i] = BACKGROUND if first_is_background & (dist2 < tb * var) else FOREGROUND
        full[i] = 0 if owned else 1


@njit(**_JIT)
def _one_mode_grey(image, w0, v0, m0, used, mask, full, steps, prune, tb, tg, var_min, var_max,
                   first_is_background):
    """:func:`_one_mode_colour` for one channel (``image`` ``(n,)``, mean plane ``m0``)."""
    w_one, k_one, n_one, w_below, k_below, n_below = steps
    for i in range(used.shape[0]):
        x0 = _F32(image[i])
        w_old, var, a0 = w0[i], v0[i], m0[i]
        d0 = a0 - x0
        dist2 = d0 * d0
        one = w_old == _ONE
        w = w_one if one else w_below
        k = k_one if one else k_below
        var_new = min(max(var + k * (dist2 - var), var_min), var_max)
        owned = (used[i] == 1) & (one | (w_old == BELOW_ONE)) & (dist2 < tg * var) & (w >= -prune)
        w0[i] = (n_one if one else n_below) if owned else w_old
        v0[i] = var_new if owned else var
        m0[i] = a0 - k * d0 if owned else a0
        mask[i] = BACKGROUND if first_is_background & (dist2 < tb * var) else FOREGROUND
        full[i] = 0 if owned else 1


@njit(**_JIT)
def _single_mode_steps(alpha, prune):
    """The owner's update terms of a one-mode pixel, for both weights such a pixel can hold.

    A pixel left with one mode holds the weight ``w (1 / w)`` (or exactly 1 when the mode
    is new), and in IEEE float32 that product is 1 or :data:`BELOW_ONE` for every ``w``
    (``tests/detectors/test_detectors_zivkovic.py`` checks all float32 mantissas). So the
    decayed and reinforced weight ``w = (1 - alpha) w_old - alpha c_T + alpha``, the
    mean/variance step ``alpha / w`` and the renormalised weight take one of two values
    per frame: computed here once, with the per-pixel formula's operations in its
    order, instead of two divisions per pixel. Returns ``(w, alpha / w, w (1 / w))`` for
    ``w_old = 1`` and then for ``w_old = BELOW_ONE``; a pixel holding any other weight
    takes the full update.
    """
    alpha1 = _ONE - alpha
    w_one = alpha1 * _ONE + prune + alpha
    w_below = alpha1 * BELOW_ONE + prune + alpha
    return (w_one, alpha / w_one, w_one * (_ONE / w_one), w_below, alpha / w_below, w_below * (_ONE / w_below))


@njit(**_JIT)
def _any_marked(full):
    """Whether some pixel of a block is marked for the full update (a vectorised OR of the flags)."""
    found = np.uint8(0)
    for i in range(full.shape[0]):
        found |= full[i]
    return found != 0


@njit(**_JIT)
def _full_updates(image, start, full, weight, variance, mean, used, mask, alpha, prune, tb, big_tb, tg,
                  var_init, var_min, var_max, shadows, tau, shadow_value):
    """The whole per-pixel update of OpenCV's MOG2 (any number of modes) for the marked pixels of a block.

    Pixel ``start + i`` is updated where ``full[i]`` is set. One call per block, not per
    pixel: the arrays are passed (and reference-counted) once.
    """
    n_mix = weight.shape[0]
    channels = mean.shape[1]
    colour = channels == 3
    alpha1 = _ONE - alpha
    for i in range(full.shape[0]):
        if not full[i]:
            continue
        p = start + i
        x0 = _F32(image[3 * p]) if colour else _F32(image[p])
        x1 = _F32(image[3 * p + 1]) if colour else _ZERO
        x2 = _F32(image[3 * p + 2]) if colour else _ZERO
        d1 = d2 = _ZERO
        background = False
        fits = False
        nmodes = np.int64(used[p])
        total = _ZERO
        m = 0
        while m < nmodes:
            w = alpha1 * weight[m, p] + prune
            swaps = 0
            if not fits:
                var = variance[m, p]
                d0 = mean[m, 0, p] - x0
                if colour:
                    d1 = mean[m, 1, p] - x1
                    d2 = mean[m, 2, p] - x2
                    dist2 = d0 * d0 + d1 * d1 + d2 * d2
                else:
                    dist2 = d0 * d0
                if total < big_tb and dist2 < tb * var:
                    background = True
                if dist2 < tg * var:
                    fits = True
                    w += alpha
                    k = alpha / w
                    mean[m, 0, p] -= k * d0
                    if colour:
                        mean[m, 1, p] -= k * d1
                        mean[m, 2, p] -= k * d2
                    var_new = var + k * (dist2 - var)
                    var_new = max(var_new, var_min)
                    var_new = min(var_new, var_max)
                    variance[m, p] = var_new
                    q = m
                    while q > 0 and not w < weight[q - 1, p]:
                        weight[q, p], weight[q - 1, p] = weight[q - 1, p], weight[q, p]
                        variance[q, p], variance[q - 1, p] = variance[q - 1, p], variance[q, p]
                        for c in range(channels):
                            mean[q, c, p], mean[q - 1, c, p] = mean[q - 1, c, p], mean[q, c, p]
                        swaps += 1
                        q -= 1
            if w < -prune:
                w = _ZERO
                nmodes -= 1
            weight[m - swaps, p] = w
            total += w
            m += 1
        inv = _ONE / total
        for j in range(nmodes):
            weight[j, p] *= inv
        if not fits and alpha > _ZERO:
            if nmodes == n_mix:
                new = n_mix - 1
            else:
                new = nmodes
                nmodes += 1
            if nmodes == 1:
                weight[new, p] = _ONE
            else:
                weight[new, p] = alpha
                for j in range(nmodes - 1):
                    weight[j, p] *= alpha1
            mean[new, 0, p] = x0
            if colour:
                mean[new, 1, p] = x1
                mean[new, 2, p] = x2
            variance[new, p] = var_init
            q = nmodes - 1
            while q > 0 and not alpha < weight[q - 1, p]:
                weight[q, p], weight[q - 1, p] = weight[q - 1, p], weight[q, p]
                variance[q, p], variance[q - 1, p] = variance[q - 1, p], variance[q, p]
                for c in range(channels):
                    mean[q, c, p], mean[q - 1, c, p] = mean[q - 1, c, p], mean[q, c, p]
                q -= 1
        used[p] = np.uint8(nmodes)
        if background:
            mask[p] = BACKGROUND
        elif shadows and _is_shadow(image, p, nmodes, weight, variance, mean, tb, big_tb, tau):
            mask[p] = shadow_value
        else:
            mask[p] = FOREGROUND


@njit(**_JIT)
def _one_mode_shadows(image, start, full, weight, variance, mean, mask, tb, big_tb, tau, shadow_value):
    """The shadow test of the foreground pixels of a block that the one-mode pass updated."""
    for i in range(full.shape[0]):
        p = start + i
        if not full[i] and mask[p] == FOREGROUND and _is_shadow(image, p, 1, weight, variance, mean, tb, big_tb,
                                                                tau):
            mask[p] = shadow_value


@njit(**_JIT)
def update(image, weight, variance, mean, used, mask, full, alpha, prune, tb, big_tb, tg,
           var_init, var_min, var_max, shadows, tau, shadow_value):
    """One frame of the MOG2 update and classification, in place.

    Parameters
    ----------
    image : ndarray
        ``(P C,)`` uint8 or float32 samples (``C`` = 1 or 3 interleaved channels), pixels
        in row-major order.
    weight, variance : ndarray
        ``(K, P)`` float32 mode weights and variances (updated in place).
    mean : ndarray
        ``(K, C, P)`` float32 mode means, one plane per mode and channel (updated in place).
    used : ndarray
        ``(P,)`` uint8 number of modes in use per pixel (updated in place).
    mask : ndarray
        ``(P,)`` uint8 output: 0 background, 255 foreground, ``shadow_value`` shadow.
    full : ndarray
        ``(BLOCK,)`` uint8 scratch: the pixels of a block that need the full update.
    alpha, prune, tb, big_tb, tg, var_init, var_min, var_max, tau : float32
        Learning rate, ``-alpha c_T``, ``Tb``, ``TB``, ``Tg``, ``varInit``, ``varMin``,
        ``varMax`` (``varMin <= varMax``) and the shadow threshold ``tau``.
    shadows : bool
        Run the shadow test on foreground pixels.
    shadow_value : uint8
        Mask value of shadow pixels.
    """
    n_pix = used.shape[0]
    colour = mean.shape[1] == 3
    first_is_background = _ZERO < big_tb
    steps = _single_mode_steps(alpha, prune)
    for start in range(0, n_pix, BLOCK):
        stop = min(start + BLOCK, n_pix)
        if colour:
            _one_mode_colour(image[3 * start:3 * stop], weight[0, start:stop], variance[0, start:stop],
                             mean[0, 0, start:stop], mean[0, 1, start:stop], mean[0, 2, start:stop],
                             used[start:stop], mask[start:stop], full, steps, prune, tb, tg, var_min, var_max,
                             first_is_background)
        else:
            _one_mode_grey(image[start:stop], weight[0, start:stop], variance[0, start:stop],
                           mean[0, 0, start:stop], used[start:stop], mask[start:stop], full, steps, prune, tb,
                           tg, var_min, var_max, first_is_background)
        if _any_marked(full[:stop - start]):
            _full_updates(image, start, full[:stop - start], weight, variance, mean, used, mask, alpha, prune, tb,
                          big_tb, tg, var_init, var_min, var_max, shadows, tau, shadow_value)
        if shadows:
            _one_mode_shadows(image, start, full[:stop - start], weight, variance, mean, mask, tb, big_tb, tau,
                              shadow_value)
