"""The static intersection: road surface, markings, sidewalks and corner buildings.

World frame (metres): origin at the centre of the intersection on the ground, ``x`` east,
``z`` north, ``y`` up; the ground is ``y = 0``. Two roads of ``2·lanes_per_direction``
lanes cross at right angles (north-south road ``|x| < hw``, east-west road ``|z| < hw``);
each arm has a zebra crosswalk in line with the sidewalks and a stop line behind it;
buildings stand on all four corner lots, which hide the cross streets from one another
(the blind spots that motivate [P] Sec. I). The camera stands on the south-west corner
(:class:`~omnibench.clips.synth.spec.CameraSpec`). Layout values are RECON.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omnibench.clips.synth.spec import LayoutSpec

ASPHALT = np.array((0.30, 0.30, 0.31), np.float32)
SIDEWALK = np.array((0.58, 0.56, 0.52), np.float32)
KERB = np.array((0.72, 0.72, 0.70), np.float32)
WHITE = np.array((0.86, 0.86, 0.84), np.float32)
YELLOW = np.array((0.85, 0.72, 0.22), np.float32)
LOT = np.array((0.34, 0.40, 0.25), np.float32)
FACADES = np.array(((0.72, 0.66, 0.56), (0.55, 0.36, 0.28), (0.62, 0.62, 0.62), (0.80, 0.78, 0.72),
                    (0.45, 0.48, 0.52), (0.70, 0.58, 0.42)), np.float32)
WINDOW = np.array((0.16, 0.19, 0.24), np.float32)


@dataclass(frozen=True, slots=True)
class Building:
    """An axis-aligned box standing on the ground: ``[x0, x1] × [0, height] × [z0, z1]``."""

    x0: float
    x1: float
    z0: float
    z1: float
    height: float
    colour: tuple[float, float, float]


class Intersection:
    """Geometry of the intersection: surface classes, albedo and buildings.

    Parameters
    ----------
    spec : LayoutSpec
        Dimensions.
    rng : numpy.random.Generator
        Draws building heights and facade colours and the asphalt noise table.
    """

    def __init__(self, spec: LayoutSpec, rng: np.random.Generator) -> None:
        self.spec = spec
        self.half_width = spec.lanes_per_direction * spec.lane_width_m
        self.sidewalk_outer = self.half_width + spec.sidewalk_m
        self.crosswalk_near = self.half_width + 0.25
        self.crosswalk_far = self.crosswalk_near + spec.crosswalk_m
        self.stop_line = self.crosswalk_far + 1.0
        self.arm_length = spec.arm_length_m
        self._noise_table = rng.uniform(-1.0, 1.0, size=(256, 256)).astype(np.float32)
        self.buildings = self._make_buildings(rng)

    # -- buildings -------------------------------------------------------------------------
    def _make_buildings(self, rng: np.random.Generator) -> tuple[Building, ...]:
        lo, hi = self.spec.building_height_m
        start = self.sidewalk_outer + 0.5
        depth = 16.0
        out: list[Building] = []
        for sx in (-1.0, 1.0):
            for sz in (-1.0, 1.0):
                blocks = [(start, start + depth, start, start + depth)]
                for along_x in (True, False):
                    a = start + depth + 1.0
                    while a < self.arm_length:
                        length = float(rng.uniform(12.0, 30.0))
                        b = min(a + length, self.arm_length)
                        blocks.append((a, b, start, start + depth) if along_x else (start, start + depth, a, b))
                        a = b + float(rng.uniform(0.5, 4.0))
                for ax0, ax1, az0, az1 in blocks:
                    xs = sorted((sx * ax0, sx * ax1))
                    zs = sorted((sz * az0, sz * az1))
                    colour = FACADES[int(rng.integers(len(FACADES)))] * float(rng.uniform(0.85, 1.1))
                    out.append(Building(xs[0], xs[1], zs[0], zs[1], float(rng.uniform(lo, hi)),
                                        tuple(float(c) for c in np.clip(colour, 0, 1))))
        return tuple(out)

    # -- surface ---------------------------------------------------------------------------
    def on_road(self, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        """True where ``(x, z)`` is carriageway (either road, within the arms)."""
        ax, az = np.abs(x), np.abs(z)
        return ((ax < self.half_width) & (az < self.arm_length)) | ((az < self.half_width) & (ax < self.arm_length))

    def _value_noise(self, x: np.ndarray, z: np.ndarray, cell: float) -> np.ndarray:
        """Bilinear value noise in ``[-1, 1]`` on a ``cell``-metre lattice (periodic table)."""
        fx, fz = x / cell, z / cell
        ix, iz = np.floor(fx), np.floor(fz)
        tx, tz = (fx - ix).astype(np.float32), (fz - iz).astype(np.float32)
        ix, iz = ix.astype(np.int64) & 255, iz.astype(np.int64) & 255
        t = self._noise_table
        a, b = t[iz, ix], t[iz, (ix + 1) & 255]
        c, d = t[(iz + 1) & 255, ix], t[(iz + 1) & 255, (ix + 1) & 255]
        return (a + (b - a) * tx) * (1 - tz) + (c + (d - c) * tx) * tz

    def ground_albedo(self, x: np.ndarray, z: np.ndarray, wet: float = 0.0) -> np.ndarray:
        """RGB albedo (float32, ``(..., 3)``) of ground points ``(x, z)``: asphalt, markings, sidewalks, lots."""
        x = np.asarray(x, np.float64)
        z = np.asarray(z, np.float64)
        hw, so = self.half_width, self.sidewalk_outer
        ax, az = np.abs(x), np.abs(z)
        out = np.empty(x.shape + (3,), np.float32)
        out[...] = LOT
        road = self.on_road(x, z)
        side = ~road & ((ax < so) | (az < so)) & (ax < self.arm_length) & (az < self.arm_length)
        out[road] = ASPHALT * (1.0 - 0.35 * wet)
        out[side] = SIDEWALK * (1.0 - 0.25 * wet)
        joints = side & ((np.abs(((x + 0.5) % 1.0) - 0.5) < 0.03) | (np.abs(((z + 0.5) % 1.0) - 0.5) < 0.03))
        out[joints] *= 0.8
        kerb = ~road & (((ax >= hw) & (ax < hw + 0.25) & (az >= hw)) | ((az >= hw) & (az < hw + 0.25) & (ax >= hw)))
        out[kerb] = KERB
        self._paint_markings(out, x, z, road)
        grain = 1.0 + 0.10 * self._value_noise(x, z, 0.7) + 0.05 * self._value_noise(x, z, 0.17)
        stain = 1.0 + 0.08 * self._value_noise(x + 311.0, z - 97.0, 6.0)
        out *= (grain * stain)[..., None]
        return np.clip(out, 0.0, 1.0)

    def _paint_markings(self, out: np.ndarray, x: np.ndarray, z: np.ndarray, road: np.ndarray) -> None:
        hw, lw = self.half_width, self.spec.lane_width_m
        near, far, stop = self.crosswalk_near, self.crosswalk_far, self.stop_line
        for along, across in ((z, x), (x, z)):  # NS road: along = z; EW road: along = x
            a_along, a_across = np.abs(along), np.abs(across)
            arm = road & (a_across < hw) & (a_along > hw)
            zebra = arm & (a_along >= near) & (a_along <= far) & (((across + 0.25) % 1.0) < 0.5)
            out[zebra] = WHITE
            # stop line across the approach half (right-hand traffic: approach is where sign(across) == -sign(along))
            stop_mask = arm & (np.abs(a_along - stop) < 0.2) & (np.sign(across) == -np.sign(along))
            out[stop_mask] = WHITE
            beyond = arm & (a_along > stop + 0.2)
            centre = beyond & (np.abs(a_across - 0.15) < 0.06)
            out[centre] = YELLOW
            for k in range(1, self.spec.lanes_per_direction):
                dashed = beyond & (np.abs(a_across - k * lw) < 0.07) & ((a_along % 9.0) < 3.0)
                out[dashed] = WHITE
            edge = beyond & (np.abs(a_across - (hw - 0.3)) < 0.07)
            out[edge] = WHITE
