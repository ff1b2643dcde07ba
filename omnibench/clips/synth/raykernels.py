"""Compiled ray–solid kernels of the renderer (numba, for speed).

The per-ray arithmetic of :meth:`Solid.intersect <omnibench.clips.synth.shapes.Solid.intersect>`
(slab test for boxes; side, top and bottom cap for vertical cylinders), run in one compiled
loop over all rays of a view instead of some forty whole-array numpy operations per solid.
Every value is float32 and every operation is the one numpy performs, in the same order and
the same precision (float32 constants, no fused multiply-add: numba's default strict IEEE
mode), so the hits are bit-identical to the numpy reference in :mod:`~omnibench.clips.synth.shapes`
(``tests/synth/test_tracing.py``); the generator's output does not change with the kernels.

Constant layouts (float32, rows per actor ``a`` and solid slot ``k``; ``kind`` 0 none,
1 box, 2 cylinder):

* camera rays (one origin, constants relative to it, :func:`trace_rays`):
  box ``lo_f, lo_y, lo_r, hi_f, hi_y, hi_r`` (``lo - o``, ``hi - o``); cylinder
  ``rel_f, oy, rel_r, c, top_rel, bottom_rel, y0, y1, r, r²``;
* shadow rays (an origin per ray, :func:`shadow_rays`): box ``lo_f, lo_y, lo_r, hi_f, hi_y,
  hi_r``; cylinder ``cf, cr, y0, y1, r, r²``.

Compiled on first use and cached on disk by numba (``cache=True``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

_F32 = np.float32
EPS = _F32(1e-6)
BOX, CYLINDER = 1, 2
_ZERO, _ONE, _TWO, _FOUR, _HALF = _F32(0.0), _F32(1.0), _F32(2.0), _F32(4.0), _F32(0.5)
_INF = _F32(np.inf)
_JIT = {"cache": True, "nogil": True, "error_model": "numpy"}


@njit(**_JIT)
def _divisor(x):
    """``where(|x| < eps, eps, x)``: the slab divisor (also the cylinder caps')."""
    return EPS if abs(x) < EPS else x


@njit(**_JIT)
def _minus_sign(x):
    """``-sign(x)`` as float32."""
    if x > _ZERO:
        return -_ONE
    if x < _ZERO:
        return _ONE
    return _ZERO


@njit(**_JIT)
def _box(lo_f, lo_y, lo_r, hi_f, hi_y, hi_r, q_f, q_y, q_r):
    """Slab test of one ray with divisors ``q``: distance (``inf`` missed) and normal components."""
    t1, t2 = lo_f / q_f, hi_f / q_f
    near_f, far_f = min(t1, t2), max(t1, t2)
    t1, t2 = lo_y / q_y, hi_y / q_y
    near_y, far_y = min(t1, t2), max(t1, t2)
    t1, t2 = lo_r / q_r, hi_r / q_r
    near_r, far_r = min(t1, t2), max(t1, t2)
    t_near = max(max(near_f, near_y), near_r)
    t_far = min(min(far_f, far_y), far_r)
    t = t_near if (t_near <= t_far and t_near > EPS) else _INF
    n_f = _minus_sign(q_f) if near_f == t_near else _ZERO
    n_y = _minus_sign(q_y) if near_y == t_near else _ZERO
    n_r = _minus_sign(q_r) if near_r == t_near else _ZERO
    return t, n_f, n_y, n_r


@njit(**_JIT)
def _cylinder(of, oy, orr, c, top_rel, bottom_rel, y0, y1, r, rr, df, dy, dr, q_y):
    """Vertical cylinder with caps: distance (``inf`` missed) and normal components."""
    a = df * df + dr * dr
    b = _TWO * (of * df + orr * dr)
    disc = b * b - (_FOUR * a) * c
    t_side = (-b - np.sqrt(max(disc, _ZERO))) / (_TWO * a)
    y_side = oy + t_side * dy
    best, n_f, n_y, n_r = _INF, _ZERO, _ZERO, _ZERO
    if disc >= _ZERO and a > EPS and t_side > EPS and y_side >= y0 and y_side <= y1:
        best = t_side
        n_f = (of + best * df) / r
        n_r = (orr + best * dr) / r
    for cap in range(2):
        t_cap = (top_rel if cap == 0 else bottom_rel) / q_y
        pf = of + t_cap * df
        pr = orr + t_cap * dr
        if t_cap > EPS and pf * pf + pr * pr <= rr and t_cap < best:
            best, n_f, n_r = t_cap, _ZERO, _ZERO
            n_y = _ONE if cap == 0 else -_ONE
    return best, n_f, n_y, n_r


@njit(**_JIT)
def trace_rays(owner, dirs, sin32, cos32, sin64, cos64, kind, consts, bounds, cull, oy,
               colour, band_y0, band_y1, band_colour, surfaces):
    """Nearest hit of camera rays with the solids of their actors.

    Parameters
    ----------
    owner : int64 (N,)
        Actor of each ray.
    dirs : float32 (N, 3)
        World ray directions.
    sin32, cos32 : float32 (A,)
        Heading sine and cosine (local directions); ``sin64, cos64`` float64 (world normals).
    kind : int8 (A, S)
        Solid kind per slot (0 none, :data:`BOX`, :data:`CYLINDER`).
    consts : float32 (A, S, 10)
        Origin-relative solid constants (module docstring).
    bounds : float32 (A, 6)
        Origin-relative box constants of each actor's bounding box.
    cull : bool (A,)
        Test an actor's solids only on rays that meet its bounding box.
    oy : float32
        Local height of the ray origin (hit heights for the colour bands).
    colour : float32 (A, S, 3); band_y0, band_y1 : float32 (A, S, B); band_colour : float32 (A, S, B, 3)
        Albedo of each solid and its side bands.
    surfaces : bool
        Also fill normals and albedo.

    Returns
    -------
    t : float32 (N,)
        Hit distance, ``inf`` where missed.
    normal : float64 (N, 3)
        World normal (zeros unless ``surfaces``).
    albedo : float32 (N, 3)
        Albedo (zeros unless ``surfaces``).
    """
    n = owner.shape[0]
    t_out = np.full(n, _INF, np.float32)
    normal = np.zeros((n, 3), np.float64)
    albedo = np.zeros((n, 3), np.float32)
    for i in range(n):
        a = owner[i]
        s, c = sin32[a], cos32[a]
        dx, dy, dz = dirs[i, 0], dirs[i, 1], dirs[i, 2]
        df = dx * s + dz * c
        dr = dx * c - dz * s
        q_f, q_y, q_r = _divisor(df), _divisor(dy), _divisor(dr)
        if cull[a]:
            tb, _, _, _ = _box(bounds[a, 0], bounds[a, 1], bounds[a, 2], bounds[a, 3], bounds[a, 4], bounds[a, 5],
                               q_f, q_y, q_r)
            if tb == _INF:
                continue
        best, best_k, nf, ny, nr = _INF, -1, _ZERO, _ZERO, _ZERO
        for k in range(kind.shape[1]):
            v = consts[a, k]
            if kind[a, k] == BOX:
                t, sf, sy, sr = _box(v[0], v[1], v[2], v[3], v[4], v[5], q_f, q_y, q_r)
            elif kind[a, k] == CYLINDER:
                t, sf, sy, sr = _cylinder(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], df, dy, dr, q_y)
            else:
                continue
            if t < best:
                best, best_k, nf, ny, nr = t, k, sf, sy, sr
        t_out[i] = best
        if not surfaces or best_k < 0:
            continue
        normal[i, 0] = np.float64(nf) * sin64[a] + np.float64(nr) * cos64[a]
        normal[i, 1] = np.float64(ny)
        normal[i, 2] = np.float64(nf) * cos64[a] + np.float64(nr) * -sin64[a]
        y_hit = oy + best * dy
        side = abs(ny) < _HALF
        chosen = -1
        for band in range(band_y0.shape[2]):
            if side and y_hit >= band_y0[a, best_k, band] and y_hit < band_y1[a, best_k, band]:
                chosen = band
        for ch in range(3):
            albedo[i, ch] = colour[a, best_k, ch] if chosen < 0 else band_colour[a, best_k, chosen, ch]
    return t_out, normal, albedo


@njit(**_JIT)
def shadow_rays(owner, points, direction, x32, z32, sin32, cos32, kind, consts, bounds, cull):
    """True for each ray ``points[i] + t·direction`` (``t > 0``) that hits a solid of actor ``owner[i]``.

    Parameters
    ----------
    owner : int64 (N,)
        Actor of each ray.
    points : float32 (N, 3)
        World ray origins.
    direction : float32 (3,)
        Common direction (towards the sun).
    x32, z32, sin32, cos32 : float32 (A,)
        Actor ground positions and heading sine and cosine.
    kind : int8 (A, S)
        Solid kind per slot.
    consts : float32 (A, S, 6)
        Solid constants (module docstring).
    bounds : float32 (A, 6)
        Box constants of each actor's bounding box.
    cull : bool (A,)
        Test an actor's solids only on rays that meet its bounding box.
    """
    n = owner.shape[0]
    blocked = np.zeros(n, np.bool_)
    dx, dy, dz = direction[0], direction[1], direction[2]
    for i in range(n):
        a = owner[i]
        s, c = sin32[a], cos32[a]
        px = points[i, 0] - x32[a]
        py = points[i, 1]
        pz = points[i, 2] - z32[a]
        of = px * s + pz * c
        orr = px * c - pz * s
        df = dx * s + dz * c
        dr = dx * c - dz * s
        q_f, q_y, q_r = _divisor(df), _divisor(dy), _divisor(dr)
        if cull[a]:
            b = bounds[a]
            tb, _, _, _ = _box(b[0] - of, b[1] - py, b[2] - orr, b[3] - of, b[4] - py, b[5] - orr, q_f, q_y, q_r)
            if tb == _INF:
                continue
        for k in range(kind.shape[1]):
            v = consts[a, k]
            if kind[a, k] == BOX:
                t, _, _, _ = _box(v[0] - of, v[1] - py, v[2] - orr, v[3] - of, v[4] - py, v[5] - orr, q_f, q_y, q_r)
            elif kind[a, k] == CYLINDER:
                rel_f = of - v[0]
                rel_r = orr - v[1]
                cc = rel_f * rel_f + rel_r * rel_r - v[5]
                t, _, _, _ = _cylinder(rel_f, py, rel_r, cc, v[3] - py, v[2] - py, v[2], v[3], v[4], v[5],
                                       df, dy, dr, q_y)
            else:
                continue
            if t < _INF:
                blocked[i] = True
                break
    return blocked
