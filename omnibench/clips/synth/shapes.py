"""Vectorised ray intersection with the solids actors are made of.

Actors are unions of oriented boxes and vertical cylinders standing in an actor frame:
``f`` forward (heading), ``r`` to the right, ``y`` up, origin on the ground at the actor's
ground position. Every function takes ``N`` rays at once (origins ``(3,)`` or ``(N, 3)``,
unit directions ``(N, 3)``, world frame of :mod:`omnibench.clips.synth.layout`) and
returns per-ray hit distances (``inf`` where missed), world normals and albedo.
These per-actor methods define the arithmetic; the renderer runs the same operations for
all actors of a view at once (:mod:`omnibench.clips.synth.tracing`, tested bit-identical).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

_EPS = 1e-6


@dataclass(frozen=True, slots=True)
class Pose:
    """Ground position ``(x, z)`` and heading ``ψ`` (from ``+z`` towards ``+x``) of an actor."""

    x: float
    z: float
    heading: float

    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        """World unit vectors of the actor's forward and right axes."""
        s, c = np.sin(self.heading), np.cos(self.heading)
        return np.array((s, 0.0, c)), np.array((c, 0.0, -s))

    def to_local(self, points: np.ndarray, directions: np.ndarray) -> tuple[Rays, Rays]:
        """World points and directions in the actor frame, as ``(f, y, r)`` component arrays."""
        s, c = float(np.sin(self.heading)), float(np.cos(self.heading))  # forward (s, 0, c), right (c, 0, -s)
        p = np.asarray(points) - np.array((self.x, 0.0, self.z), np.asarray(points).dtype)
        px, py, pz = (p[..., 0], p[..., 1], p[..., 2])
        dx, dy, dz = directions[:, 0], directions[:, 1], directions[:, 2]
        o = (px * s + pz * c, py, px * c - pz * s)
        if p.ndim == 1:  # one origin: plain floats keep the per-ray arithmetic in the rays' dtype
            o = tuple(float(v) for v in o)
        d = (dx * s + dz * c, dy, dx * c - dz * s)
        return o, d

    def to_world_normals(self, nf: np.ndarray, ny: np.ndarray, nr: np.ndarray) -> np.ndarray:
        """Rotate actor-frame normal components to world normals ``(N, 3)``."""
        fwd, right = self.axes()
        return np.stack([nf * fwd[0] + nr * right[0], ny, nf * fwd[2] + nr * right[2]], axis=1)


Rays = tuple[np.ndarray | float, np.ndarray | float, np.ndarray | float]


@dataclass(frozen=True, slots=True)
class Band:
    """A horizontal colour band ``y0 <= y < y1`` on the sides of a solid (windows, trousers, tyres)."""

    y0: float
    y1: float
    colour: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Solid:
    """A box (``radius`` None) or vertical cylinder of an actor, in the actor frame.

    Parameters
    ----------
    centre_f, centre_r : float
        Position of the solid's axis in the actor frame, metres.
    y0, y1 : float
        Bottom and top height.
    half_f, half_r : float
        Box half length and half width (boxes only).
    radius : float or None
        Cylinder radius; None for a box.
    colour : tuple of float
        Albedo (RGB, 0..1).
    bands : tuple of Band
        Side colour bands.
    """

    centre_f: float
    centre_r: float
    y0: float
    y1: float
    colour: tuple[float, float, float]
    half_f: float = 0.0
    half_r: float = 0.0
    radius: float | None = None
    bands: tuple[Band, ...] = ()

    def extent(self) -> tuple[float, float, float, float]:
        """Bounds ``(f0, f1, r0, r1)`` of the solid's footprint in the actor frame."""
        hf = self.radius if self.radius is not None else self.half_f
        hr = self.radius if self.radius is not None else self.half_r
        return (self.centre_f - hf, self.centre_f + hf, self.centre_r - hr, self.centre_r + hr)

    def intersect(self, o: Rays, d: Rays) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Nearest positive hit of local rays ``o + t d``: distance and local normal components ``(f, y, r)``."""
        if self.radius is None:
            return self._box(o, d)
        return self._cylinder(o, d)

    def _box(self, o: Rays, d: Rays) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        lo = (self.centre_f - self.half_f, self.y0, self.centre_r - self.half_r)
        hi = (self.centre_f + self.half_f, self.y1, self.centre_r + self.half_r)
        near, far, signs = [], [], []
        for a in range(3):
            da = np.where(np.abs(d[a]) < _EPS, _EPS, d[a])
            t1, t2 = (lo[a] - o[a]) / da, (hi[a] - o[a]) / da
            near.append(np.minimum(t1, t2))
            far.append(np.maximum(t1, t2))
            signs.append(-np.sign(da))
        t_near = np.maximum(np.maximum(near[0], near[1]), near[2])
        t_far = np.minimum(np.minimum(far[0], far[1]), far[2])
        hit = (t_near <= t_far) & (t_near > _EPS)
        t = np.where(hit, t_near, np.inf)
        normals = [np.where(near[a] == t_near, signs[a], 0.0) for a in range(3)]
        return t, normals[0], normals[1], normals[2]

    def _cylinder(self, o: Rays, d: Rays) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        r = float(self.radius)
        of, oy, orr = o[0] - self.centre_f, o[1], o[2] - self.centre_r
        df, dy, dr = d
        a = df * df + dr * dr
        b = 2.0 * (of * df + orr * dr)
        c = of * of + orr * orr - r * r
        disc = b * b - 4 * a * c
        with np.errstate(invalid="ignore", divide="ignore"):
            t_side = (-b - np.sqrt(np.maximum(disc, 0.0))) / (2 * a)
        y_side = oy + t_side * dy
        side_ok = (disc >= 0) & (a > _EPS) & (t_side > _EPS) & (y_side >= self.y0) & (y_side <= self.y1)
        best = np.where(side_ok, t_side, np.inf)
        with np.errstate(invalid="ignore"):
            nf = np.where(side_ok, (of + best * df) / r, 0.0)
            nr = np.where(side_ok, (orr + best * dr) / r, 0.0)
        ny = np.zeros_like(best)
        safe_dy = np.where(np.abs(dy) < _EPS, _EPS, dy)
        for cap_y, up in ((self.y1, 1.0), (self.y0, -1.0)):
            t_cap = (cap_y - oy) / safe_dy
            pf, pr = of + t_cap * df, orr + t_cap * dr
            ok = (t_cap > _EPS) & (pf * pf + pr * pr <= r * r) & (t_cap < best)
            best = np.where(ok, t_cap, best)
            nf, nr, ny = np.where(ok, 0.0, nf), np.where(ok, 0.0, nr), np.where(ok, up, ny)
        return best, nf, ny, nr

    def albedo(self, y_hit: np.ndarray, normal_y: np.ndarray) -> np.ndarray:
        """Albedo ``(N, 3)`` at local hit heights (bands apply to the sides, not the top)."""
        out = np.empty((len(y_hit), 3), np.float32)
        out[:] = self.colour
        side = np.abs(normal_y) < 0.5
        for band in self.bands:
            out[side & (y_hit >= band.y0) & (y_hit < band.y1)] = band.colour
        return out


@dataclass(frozen=True, slots=True)
class ActorShape:
    """The solids of one actor and its overall bounds in the actor frame."""

    solids: tuple[Solid, ...]
    bounds: tuple[float, float, float, float, float] = field(init=False, compare=False)

    def __post_init__(self) -> None:
        """Compute :attr:`bounds`, ``(f0, f1, r0, r1, height)`` enclosing every solid."""
        ext = np.array([s.extent() for s in self.solids])
        object.__setattr__(self, "bounds", (float(ext[:, 0].min()), float(ext[:, 1].max()), float(ext[:, 2].min()),
                                            float(ext[:, 3].max()), max(s.y1 for s in self.solids)))

    def corners(self, pose: Pose, height: float | None = None) -> np.ndarray:
        """World points ``(8, 3)`` of the actor's bounding box (for footprints)."""
        f0, f1, r0, r1, top = self.bounds
        top = top if height is None else height
        fwd, right = pose.axes()
        base = np.array((pose.x, 0.0, pose.z))
        pts = [base + f * fwd + r * right + np.array((0.0, y, 0.0))
               for f in (f0, f1) for r in (r0, r1) for y in (0.0, top)]
        return np.array(pts)

    def nearest_ground_distance(self, pose: Pose, foot: np.ndarray) -> float:
        """Ground distance from ``foot`` ``(x, z)`` to the nearest point of the actor's footprint.

        The footprint is the union of the solids' ground rectangles/discs; 0 when the foot
        is inside it (the distance to the ground contact point nearest the camera).
        """
        fwd, right = pose.axes()
        rel = np.array((foot[0] - pose.x, 0.0, foot[1] - pose.z))
        pf, pr = float(rel @ fwd), float(rel @ right)
        best = np.inf
        for s in self.solids:
            if s.radius is not None:
                dist = max(0.0, float(np.hypot(pf - s.centre_f, pr - s.centre_r)) - s.radius)
            else:
                df = max(abs(pf - s.centre_f) - s.half_f, 0.0)
                dr = max(abs(pr - s.centre_r) - s.half_r, 0.0)
                dist = float(np.hypot(df, dr))
            best = min(best, dist)
        return best

    def _bounds_hit(self, o: Rays, d: Rays) -> np.ndarray | None:
        """Rays that meet the bounding box (None when culling would not pay: few rays)."""
        if len(d[0]) < 2048:
            return None
        f0, f1, r0, r1, top = self.bounds
        box = Solid(0.5 * (f0 + f1), 0.5 * (r0 + r1), 0.0, top, (0.0, 0.0, 0.0),
                    half_f=0.5 * (f1 - f0), half_r=0.5 * (r1 - r0))
        t, *_ = box.intersect(o, d)
        return np.isfinite(t)

    def trace(self, pose: Pose, origin: np.ndarray, directions: np.ndarray, _bounded: bool = False
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Nearest hit of rays from one world ``origin``: distance ``(N,)``, world normal ``(N, 3)``, albedo ``(N, 3)``."""
        n = len(directions)
        o, d = pose.to_local(origin, directions)
        hit = None if _bounded else self._bounds_hit(o, d)
        if hit is not None:  # trace the solids only on rays through the actor's bounding box
            full_t = np.full(n, np.inf)
            full_n = np.zeros((n, 3))
            full_a = np.zeros((n, 3), np.float32)
            if hit.any():
                sub_t, sub_n, sub_a = self.trace(pose, origin, directions[hit], _bounded=True)
                full_t[hit], full_n[hit], full_a[hit] = sub_t, sub_n, sub_a
            return full_t, full_n, full_a
        dt = directions.dtype
        t_best = np.full(n, np.inf, dt)
        nf, ny, nr = np.zeros(n, dt), np.zeros(n, dt), np.zeros(n, dt)
        albedo = np.zeros((n, 3), np.float32)
        for solid in self.solids:
            t, sf, sy, sr = solid.intersect(o, d)
            closer = t < t_best
            if not closer.any():
                continue
            t_best = np.where(closer, t, t_best)
            nf, ny, nr = np.where(closer, sf, nf), np.where(closer, sy, ny), np.where(closer, sr, nr)
            y_hit = o[1] + t[closer] * d[1][closer]
            albedo[closer] = solid.albedo(y_hit, sy[closer])
        return t_best, pose.to_world_normals(nf, ny, nr), albedo

    def blocks(self, pose: Pose, origins: np.ndarray, direction: np.ndarray, _bounded: bool = False) -> np.ndarray:
        """True for each ray ``origins[i] + t·direction`` (``t > 0``) that hits a solid (shadow rays)."""
        o, d = pose.to_local(origins, np.broadcast_to(np.asarray(direction, origins.dtype), origins.shape))
        blocked = np.zeros(len(origins), bool)
        hit = None if _bounded else self._bounds_hit(o, d)
        if hit is not None:
            if hit.any():
                blocked[hit] = self.blocks(pose, origins[hit], direction, _bounded=True)
            return blocked
        for solid in self.solids:
            t, *_ = solid.intersect(o, d)
            blocked |= np.isfinite(t)
        return blocked
