"""Ray tests of all actors of one view at once.

:meth:`ActorShape.trace <omnibench.clips.synth.shapes.ActorShape.trace>` and
:meth:`~omnibench.clips.synth.shapes.ActorShape.blocks` test the rays of one actor; a
frame holds a hundred actors or more, most of them far away with a few dozen pixels each,
so per-actor calls spend their time in Python and numpy call overhead. Here the rays of
every actor of a view are concatenated (each ray tagged with its actor) and tested in one
compiled loop (:mod:`~omnibench.clips.synth.raykernels`) against per-actor constants
gathered in an :class:`ActorTable`. The constants are formed as the per-actor path forms
them (float64 per actor, rounded once to float32) and the kernels repeat its float32
arithmetic operation for operation, so the results are bit-identical to the per-actor path.
"""

from __future__ import annotations

import numpy as np

from omnibench.clips.synth import raykernels
from omnibench.clips.synth.shapes import ActorShape, Pose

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
        self.kind = np.zeros((self.count, self.slots), np.int8)
        for a, rows in enumerate(packed):
            self.solids[a, :len(rows)] = rows
            self.kind[a, :len(rows)] = np.where(rows[:, _CYL] > 0, raykernels.CYLINDER, raykernels.BOX)
        self.x = np.array([p.x for p in poses])
        self.z = np.array([p.z for p in poses])
        heading = np.array([p.heading for p in poses])
        self.sin, self.cos = np.sin(heading), np.cos(heading)
        self.bounds = np.array([s.bounds for s in shapes]).reshape(-1, 5)
        self.colour = self.solids[:, :, _COL:_COL + 3].astype(np.float32)
        bands = self.solids[:, :, _BAND:].reshape(self.count, self.slots, _MAX_BANDS, 5)
        self.band_y0 = np.ascontiguousarray(bands[..., 0], np.float32)
        self.band_y1 = np.ascontiguousarray(bands[..., 1], np.float32)
        self.band_colour = np.ascontiguousarray(bands[..., 2:], np.float32)

    def _bounds_rows(self) -> np.ndarray:
        """The bounding box of each actor as a packed box (the solid ``ActorShape._bounds_hit`` tests)."""
        f0, f1, r0, r1, top = self.bounds.T
        rows = np.zeros((self.count, _FIELDS))
        rows[:, _CF], rows[:, _CR], rows[:, _Y1] = 0.5 * (f0 + f1), 0.5 * (r0 + r1), top
        rows[:, _HF], rows[:, _HR] = 0.5 * (f1 - f0), 0.5 * (r1 - r0)
        return rows

    def _cull(self, owner: np.ndarray) -> np.ndarray:
        """Actors whose solids are tested only on rays through their bounding box (as ``ActorShape._bounds_hit``)."""
        return np.bincount(owner, minlength=self.count) >= _BOUNDS_MIN_RAYS

    def _f32(self, values: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(values, np.float32)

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
        px, py, pz = origin[0] - self.x, float(origin[1]), origin[2] - self.z
        o = (px * self.sin + pz * self.cos, py, px * self.cos - pz * self.sin)  # float64 per actor
        consts = np.zeros((self.count, self.slots, 10))
        boxes, cylinders = self.kind == raykernels.BOX, self.kind == raykernels.CYLINDER
        consts[boxes, :6] = _origin_relative(self.solids, o, is_cyl=False)[boxes]
        consts[cylinders] = _origin_relative(self.solids, o, is_cyl=True)[cylinders]
        bounds = _origin_relative(self._bounds_rows()[:, None], o, is_cyl=False)[:, 0]
        t, normal, albedo = raykernels.trace_rays(
            np.ascontiguousarray(owner, np.int64), self._f32(dirs), self._f32(self.sin), self._f32(self.cos),
            self.sin, self.cos, self.kind, self._f32(consts), self._f32(bounds), self._cull(owner), np.float32(py),
            self.colour, self.band_y0, self.band_y1, self.band_colour, surfaces)
        return (t, normal, albedo) if surfaces else (t, None, None)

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
        consts = np.zeros((self.count, self.slots, 6))
        boxes, cylinders = self.kind == raykernels.BOX, self.kind == raykernels.CYLINDER
        consts[boxes] = _solid_constants(self.solids, is_cyl=False)[boxes]
        consts[cylinders] = _solid_constants(self.solids, is_cyl=True)[cylinders]
        bounds = _solid_constants(self._bounds_rows(), is_cyl=False)
        return raykernels.shadow_rays(
            np.ascontiguousarray(owner, np.int64), self._f32(points), self._f32(direction),
            self._f32(self.x), self._f32(self.z), self._f32(self.sin), self._f32(self.cos),
            self.kind, self._f32(consts), self._f32(bounds), self._cull(owner))


def _origin_relative(solids: np.ndarray, o: tuple, is_cyl: bool) -> np.ndarray:
    """Solid constants relative to a per-actor float64 origin, rounded once to float32 (``(..., 6)`` or ``(..., 10)``).

    ``solids`` is ``(A, S, fields)``; ``o`` holds ``(A,)`` arrays (the origin's local ``f`` and
    ``r``) and the common local height. Box: ``lo - o, hi - o``; cylinder: ``rel_f, oy, rel_r,
    c, y1 - oy, y0 - oy, y0, y1, r, r²``, all formed in float64 as ``Solid.intersect`` does.
    """
    of, oy, orr = o[0][:, None], o[1], o[2][:, None]
    cf, cr, y0, y1 = solids[..., _CF], solids[..., _CR], solids[..., _Y0], solids[..., _Y1]
    if not is_cyl:
        hf, hr = solids[..., _HF], solids[..., _HR]
        parts = ((cf - hf) - of, y0 - oy, (cr - hr) - orr, (cf + hf) - of, y1 - oy, (cr + hr) - orr)
    else:
        r = solids[..., _RAD]
        rel_f, rel_r = of - cf, orr - cr
        c = rel_f * rel_f + rel_r * rel_r - r * r
        parts = (rel_f, np.full_like(cf, oy), rel_r, c, y1 - oy, y0 - oy, y0, y1, r, r * r)
    return np.stack([np.asarray(v, np.float32) for v in parts], axis=-1)


def _solid_constants(solids: np.ndarray, is_cyl: bool) -> np.ndarray:
    """Solid constants for rays with their own origins, each rounded once from float64 to float32.

    Box: ``lo, hi`` (``(..., 6)``); cylinder: ``cf, cr, y0, y1, r, r²``.
    """
    cf, cr, y0, y1 = solids[..., _CF], solids[..., _CR], solids[..., _Y0], solids[..., _Y1]
    if not is_cyl:
        hf, hr = solids[..., _HF], solids[..., _HR]
        parts = (cf - hf, y0, cr - hr, cf + hf, y1, cr + hr)
    else:
        r = solids[..., _RAD]
        parts = (cf, cr, y0, y1, r, r * r)
    return np.stack([np.asarray(v, np.float32) for v in parts], axis=-1)
