"""Ray tests of all actors of one view in whole-array operations (issue 4 "Renderer").

:meth:`ActorShape.trace <omnibench.clips.synth.shapes.ActorShape.trace>` and
:meth:`~omnibench.clips.synth.shapes.ActorShape.blocks` test the rays of one actor; a
frame holds a hundred actors or more, most of them far away with a few dozen pixels each,
so per-actor calls spend their time in Python and numpy call overhead. Here the rays of
every actor of a view are concatenated (each ray tagged with its actor) and the solids are
tested slot by slot (the k-th solid of every actor at once) with per-ray parameters
gathered from an :class:`ActorTable`. The arithmetic is the per-actor arithmetic, operation
for operation and in the same precision (float32 rays, float64 per-actor constants), so the
results are bit-identical to the per-actor path.
"""

from __future__ import annotations

import numpy as np

from omnibench.clips.synth.shapes import ActorShape, Pose

_EPS = 1e-6
_MAX_BANDS = 2
_BOUNDS_MIN_RAYS = 2048  # ActorShape culls by its bounding box from this many rays on
# columns of a packed solid
_CYL, _CF, _CR, _Y0, _Y1, _HF, _HR, _RAD, _COL = 0, 1, 2, 3, 4, 5, 6, 7, 8
_BAND = 11  # band b: y0, y1, r, g, b at _BAND + 5 b
_FIELDS = _BAND + 5 * _MAX_BANDS


def pack_shape(shape: ActorShape) -> np.ndarray:
    """The solids of ``shape`` as rows of numbers ``(n_solids, fields)`` (see :class:`ActorTable`)."""
    rows = np.zeros((len(shape.solids), _FIELDS))
    for k, s in enumerate(shape.solids):
        if len(s.bands) > _MAX_BANDS:
            raise ValueError(f"a solid has {len(s.bands)} colour bands, at most {_MAX_BANDS} are supported")
        rows[k, :_COL] = (s.radius is not None, s.centre_f, s.centre_r, s.y0, s.y1, s.half_f, s.half_r,
                          s.radius or 0.0)
        rows[k, _COL:_COL + 3] = s.colour
        for b in range(_MAX_BANDS):
            band = s.bands[b] if b < len(s.bands) else None
            at = _BAND + 5 * b
            rows[k, at:at + 5] = (band.y0, band.y1, *band.colour) if band else (np.inf, -np.inf, 0.0, 0.0, 0.0)
    return rows


class ActorTable:
    """Poses and packed solids of the actors of one frame.

    Parameters
    ----------
    shapes : list of ActorShape
        The actors' bodies.
    packed : list of ndarray
        :func:`pack_shape` of each body (cached by the caller).
    poses : list of Pose
        The actors' poses in this frame.
    """

    def __init__(self, shapes: list[ActorShape], packed: list[np.ndarray], poses: list[Pose]) -> None:
        self.count = len(shapes)
        self.slots = max((len(p) for p in packed), default=0)
        self.solids = np.zeros((self.count, self.slots, _FIELDS))
        self.has = np.zeros((self.count, self.slots), bool)
        for a, rows in enumerate(packed):
            self.solids[a, :len(rows)] = rows
            self.has[a, :len(rows)] = True
        self.x = np.array([p.x for p in poses])
        self.z = np.array([p.z for p in poses])
        heading = np.array([p.heading for p in poses])
        self.sin, self.cos = np.sin(heading), np.cos(heading)
        self.bounds = np.array([s.bounds for s in shapes]).reshape(-1, 5)
        self.colour = self.solids[:, :, _COL:_COL + 3].astype(np.float32)
        bands = self.solids[:, :, _BAND:].reshape(self.count, self.slots, _MAX_BANDS, 5)
        self.band_y0, self.band_y1 = bands[..., 0].astype(np.float32), bands[..., 1].astype(np.float32)
        self.band_colour = bands[..., 2:].astype(np.float32)

    def _albedo(self, owner: np.ndarray, k: int, y_hit: np.ndarray, normal_y: np.ndarray) -> np.ndarray:
        """Albedo ``(N, 3)`` of the ``k``-th solids of actors ``owner`` (as ``Solid.albedo``: bands on the sides only)."""
        out = np.take(self.colour[:, k], owner, axis=0)  # np.take: rows gathered far faster than by indexing
        side = np.abs(normal_y) < 0.5
        for b in range(_MAX_BANDS):
            inside = np.flatnonzero(side & (y_hit >= self.band_y0[owner, k, b]) & (y_hit < self.band_y1[owner, k, b]))
            out[inside] = np.take(self.band_colour[:, k, b], owner[inside], axis=0)
        return out

    # -- frames --------------------------------------------------------------------
    def _local_dirs(self, owner: np.ndarray, dirs: np.ndarray) -> tuple[np.ndarray, ...]:
        """World directions in each ray's actor frame ``(f, y, r)``, float32 (as ``Pose.to_local``)."""
        s, c = self.sin.astype(np.float32)[owner], self.cos.astype(np.float32)[owner]
        dx, dy, dz = dirs[:, 0], dirs[:, 1], dirs[:, 2]
        return dx * s + dz * c, dy, dx * c - dz * s

    def _bounds_rows(self) -> np.ndarray:
        """The bounding box of each actor as a packed box (the solid ``ActorShape._bounds_hit`` tests)."""
        f0, f1, r0, r1, top = self.bounds.T
        rows = np.zeros((self.count, _FIELDS))
        rows[:, _CF], rows[:, _CR], rows[:, _Y1] = 0.5 * (f0 + f1), 0.5 * (r0 + r1), top
        rows[:, _HF], rows[:, _HR] = 0.5 * (f1 - f0), 0.5 * (r1 - r0)
        return rows

    # -- camera rays ----------------------------------------------------------------
    def trace(self, origin: np.ndarray, owner: np.ndarray, dirs: np.ndarray, surfaces: bool = True
              ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Nearest hit of rays from one world ``origin`` with their actors.

        Parameters
        ----------
        origin : ndarray, shape (3,)
            Camera centre (world frame).
        owner : ndarray of int, shape (N,)
            Actor of each ray.
        dirs : ndarray, float32, shape (N, 3)
            World ray directions.
        surfaces : bool
            Also return normals and albedo (False: distances only, for the id buffer).

        Returns
        -------
        t : ndarray, float32 (N,)
            Hit distance, ``inf`` where missed.
        normal : ndarray, float64 (N, 3), or None
            World normal.
        albedo : ndarray, float32 (N, 3), or None
        """
        px, py, pz = origin[0] - self.x, origin[1], origin[2] - self.z
        o = (px * self.sin + pz * self.cos, float(py), px * self.cos - pz * self.sin)  # float64 per actor
        d = _ray_terms(self._local_dirs(owner, dirs))
        n = len(owner)
        t_best = np.full(n, np.inf, np.float32)
        nf, ny, nr = np.zeros(n, np.float32), np.zeros(n, np.float32), np.zeros(n, np.float32)
        albedo = np.zeros((n, 3), np.float32)
        oy32 = np.float32(o[1])
        live = self._in_bounds(owner, d, o, per_actor=True)
        for k in range(self.slots):
            rays = live[self.has[owner[live], k]]
            if rays.size == 0:
                continue
            t, sf, sy, sr = self._slot(k, owner, rays, d, o, per_actor=True)
            closer = t < t_best[rays]
            sel = rays[closer]
            t_best[sel] = t[closer]
            if surfaces:
                nf[sel], ny[sel], nr[sel] = sf[closer], sy[closer], sr[closer]
                y_hit = oy32 + t[closer] * d[1][sel]
                albedo[sel] = self._albedo(owner[sel], k, y_hit, sy[closer])
        if not surfaces:
            return t_best, None, None
        s, c = self.sin[owner], self.cos[owner]  # forward (s, 0, c), right (c, 0, -s), float64
        normal = np.stack([nf * s + nr * c, ny.astype(np.float64), nf * c + nr * -s], axis=1)
        return t_best, normal, albedo

    # -- shadow rays ----------------------------------------------------------------
    def blocks(self, points: np.ndarray, owner: np.ndarray, direction: np.ndarray) -> np.ndarray:
        """True for each ray ``points[i] + t·direction`` (``t > 0``) that hits actor ``owner[i]``.

        Parameters
        ----------
        points : ndarray, float32, shape (N, 3)
            Ray origins (world frame).
        owner : ndarray of int, shape (N,)
            Actor of each ray.
        direction : ndarray, shape (3,)
            Common direction (towards the sun).
        """
        n = len(owner)
        x, z = self.x.astype(np.float32)[owner], self.z.astype(np.float32)[owner]
        s, c = self.sin.astype(np.float32)[owner], self.cos.astype(np.float32)[owner]
        px, py, pz = points[:, 0] - x, points[:, 1], points[:, 2] - z
        o = (px * s + pz * c, py, px * c - pz * s)
        dirs = np.broadcast_to(np.asarray(direction, np.float32), (n, 3))
        d = _ray_terms(self._local_dirs(owner, dirs))
        blocked = np.zeros(n, bool)
        live = self._in_bounds(owner, d, o, per_actor=False)
        for k in range(self.slots):
            rays = live[self.has[owner[live], k]]
            if rays.size:
                t, *_ = self._slot(k, owner, rays, d, tuple(a[rays] for a in o), per_actor=False)
                blocked[rays[np.isfinite(t)]] = True
        return blocked

    def _in_bounds(self, owner: np.ndarray, d: tuple[np.ndarray, ...], o: tuple, per_actor: bool) -> np.ndarray:
        """Rays worth testing against the solids: all rays of actors with few rays, and the rays
        of the other actors that meet the actor's bounding box (``ActorShape._bounds_hit``)."""
        counts = np.bincount(owner, minlength=self.count)
        big = np.flatnonzero((counts >= _BOUNDS_MIN_RAYS)[owner])
        if big.size == 0:
            return np.arange(len(owner))
        ray_o = o if per_actor else tuple(a[big] for a in o)
        t, *_ = self._slot(-1, owner, big, d, ray_o, per_actor=per_actor)
        keep = np.ones(len(owner), bool)
        keep[big[~np.isfinite(t)]] = False
        return np.flatnonzero(keep)

    # -- one solid of every actor -----------------------------------------------------
    def _slot(self, k: int, owner: np.ndarray, rays: np.ndarray, d: tuple[np.ndarray, ...], o: tuple,
              per_actor: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Hits of rays ``rays`` with the ``k``-th solid of their actors (``k = -1``: bounding boxes).

        ``d`` holds the per-ray terms of :func:`_ray_terms` for all rays.

        ``o`` is the local ray origin: float64 per actor (``per_actor``, camera rays; the
        origin-relative constants are formed in float64 and rounded once, as with the scalar
        origin of ``Solid.intersect``) or float32 per ray in ``rays`` (shadow rays).
        """
        solids = self._bounds_rows() if k < 0 else self.solids[:, k]
        own = owner[rays]
        t = np.full(rays.size, np.inf, np.float32)
        nf, ny, nr = np.zeros(rays.size, np.float32), np.zeros(rays.size, np.float32), np.zeros(rays.size, np.float32)
        cyl = solids[own, _CYL] > 0
        for is_cyl, kernel in ((False, _box_hits), (True, _cylinder_hits)):
            part = np.flatnonzero(cyl) if is_cyl else np.flatnonzero(~cyl)
            if part.size == 0:
                continue
            who = own[part]
            if per_actor:
                consts = tuple(v[who] for v in _origin_relative(solids, o, is_cyl))
            else:
                consts = _ray_relative(tuple(v[who] for v in _solid_constants(solids, is_cyl)),
                                       tuple(a[part] for a in o), is_cyl)
            sel = rays[part]
            t[part], nf[part], ny[part], nr[part] = kernel(consts, tuple(a[sel] for a in d))
        return t, nf, ny, nr


def _ray_terms(d: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
    """Per-ray float32 terms shared by every solid (formed once per call, not once per solid).

    ``(df, dy, dr)``, the slab divisors ``where(|d| < eps, eps, d)`` (also the cylinder caps'),
    the slab normal signs ``-sign(divisor)``, and the cylinder's ``a = df² + dr²``, ``2a``, ``4a``.
    """
    divisors = tuple(np.where(np.abs(x) < _EPS, _EPS, x) for x in d)
    a = d[0] * d[0] + d[2] * d[2]
    return (*d, *divisors, *(-np.sign(x) for x in divisors), a, 2 * a, 4 * a)


def _origin_relative(solids: np.ndarray, o: tuple, is_cyl: bool) -> tuple[np.ndarray, ...]:
    """Per-actor float32 constants of a solid relative to a per-actor float64 origin."""
    of, oy, orr = o
    cf, cr, y0, y1 = solids[:, _CF], solids[:, _CR], solids[:, _Y0], solids[:, _Y1]
    f32 = np.float32
    if not is_cyl:
        hf, hr = solids[:, _HF], solids[:, _HR]
        lo = ((cf - hf) - of, y0 - oy, (cr - hr) - orr)
        hi = ((cf + hf) - of, y1 - oy, (cr + hr) - orr)
        return tuple(v.astype(f32) for v in (*lo, *hi))
    r = solids[:, _RAD]
    rel_f, rel_r = of - cf, orr - cr
    c = rel_f * rel_f + rel_r * rel_r - r * r
    oy_arr = np.full(len(cf), oy)
    return tuple(v.astype(f32) for v in (rel_f, oy_arr, rel_r, c, y1 - oy, y0 - oy, y0, y1, r, r * r))


def _solid_constants(solids: np.ndarray, is_cyl: bool) -> tuple[np.ndarray, ...]:
    """Per-actor float32 constants of a solid, each rounded once from float64 (as Python floats are)."""
    f32 = np.float32
    cf, cr, y0, y1 = solids[:, _CF], solids[:, _CR], solids[:, _Y0], solids[:, _Y1]
    if not is_cyl:
        hf, hr = solids[:, _HF], solids[:, _HR]
        return tuple(v.astype(f32) for v in (cf - hf, y0, cr - hr, cf + hf, y1, cr + hr))
    r = solids[:, _RAD]
    return tuple(v.astype(f32) for v in (cf, cr, y0, y1, r, r * r))


def _ray_relative(consts: tuple[np.ndarray, ...], o: tuple[np.ndarray, ...], is_cyl: bool
                  ) -> tuple[np.ndarray, ...]:
    """Per-ray float32 constants of a solid relative to float32 per-ray origins (shadow rays)."""
    of, oy, orr = o
    if not is_cyl:
        lo_f, lo_y, lo_r, hi_f, hi_y, hi_r = consts
        return lo_f - of, lo_y - oy, lo_r - orr, hi_f - of, hi_y - oy, hi_r - orr
    cf, cr, y0, y1, r, rr = consts
    rel_f, rel_r = of - cf, orr - cr
    c = rel_f * rel_f + rel_r * rel_r - rr
    return rel_f, oy, rel_r, c, y1 - oy, y0 - oy, y0, y1, r, rr


def _box_hits(consts: tuple[np.ndarray, ...], d: tuple[np.ndarray, ...]
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Slab test (as ``Solid._box``) from ``lo - o`` and ``hi - o`` per ray and :func:`_ray_terms`."""
    near, far, signs = [], [], d[6:9]
    for a in range(3):
        da = d[3 + a]
        t1, t2 = consts[a] / da, consts[3 + a] / da
        near.append(np.minimum(t1, t2))
        far.append(np.maximum(t1, t2))
    t_near = np.maximum(np.maximum(near[0], near[1]), near[2])
    t_far = np.minimum(np.minimum(far[0], far[1]), far[2])
    hit = (t_near <= t_far) & (t_near > _EPS)
    t = np.where(hit, t_near, np.inf)
    normals = [np.where(near[a] == t_near, signs[a], 0.0) for a in range(3)]
    return t, normals[0], normals[1], normals[2]


def _cylinder_hits(consts: tuple[np.ndarray, ...], d: tuple[np.ndarray, ...]
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Vertical cylinder with caps (as ``Solid._cylinder``) from per-ray origin-relative constants."""
    of, oy, orr, c, top_rel, bottom_rel, y0, y1, r, rr = consts
    df, dy, dr, safe_dy, a, two_a, four_a = d[0], d[1], d[2], d[4], d[9], d[10], d[11]
    b = 2.0 * (of * df + orr * dr)
    disc = b * b - four_a * c
    with np.errstate(invalid="ignore", divide="ignore"):
        t_side = (-b - np.sqrt(np.maximum(disc, 0.0))) / two_a
    y_side = oy + t_side * dy
    side_ok = (disc >= 0) & (a > _EPS) & (t_side > _EPS) & (y_side >= y0) & (y_side <= y1)
    best = np.where(side_ok, t_side, np.inf)
    with np.errstate(invalid="ignore"):
        nf = np.where(side_ok, (of + best * df) / r, 0.0)
        nr = np.where(side_ok, (orr + best * dr) / r, 0.0)
    ny = np.zeros_like(best)
    for cap_rel, up in ((top_rel, 1.0), (bottom_rel, -1.0)):
        t_cap = cap_rel / safe_dy
        pf, pr = of + t_cap * df, orr + t_cap * dr
        ok = (t_cap > _EPS) & (pf * pf + pr * pr <= rr) & (t_cap < best)
        best = np.where(ok, t_cap, best)
        nf, nr, ny = np.where(ok, 0.0, nf), np.where(ok, 0.0, nr), np.where(ok, up, ny)
    return best, nf, ny, nr
