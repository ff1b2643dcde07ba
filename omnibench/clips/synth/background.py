"""The static background of a view, ray-traced once per clip.

For every pixel ray of a :class:`~omnibench.clips.synth.views.RayView`: the nearest hit
among the ground plane and the corner buildings (or the sky), its distance, surface kind,
world hit point, and its radiance split into an ambient part ``A`` and a direct-sun part
``S`` (Lambert ``max(0, n·s)``, zero where a building casts its shadow), so that a frame
is ``A + c·S`` with the per-frame cloud factor ``c`` ([P] Sec. V: sunny vs cloudy).
Vignetting and rain haze are folded in here because they do not change over time.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from omnibench.camera.erp import direction_to_erp
from omnibench.clips.synth.layout import WINDOW, Building, Intersection
from omnibench.clips.synth.rig import CameraRig
from omnibench.clips.synth.spec import SceneSpec
from omnibench.clips.synth.views import RayView, box_points, dot3, rotate

SKY, GROUND, BUILDING = 0, 1, 2
_HAZE_RANGE_M = 70.0


@dataclass
class Lighting:
    """Light of a scene in world terms (derived from :class:`~omnibench.clips.synth.spec.LightingSpec`)."""

    sun_dir: np.ndarray  # unit vector towards the sun
    sun_rgb: np.ndarray
    ambient_rgb: np.ndarray
    sky_rgb: np.ndarray
    haze_rgb: np.ndarray
    haze: float
    wet: float

    @classmethod
    def from_scene(cls, scene: SceneSpec) -> Lighting:
        """Sun direction from elevation/azimuth (azimuth from north towards east) and colours."""
        light = scene.lighting
        el, az = np.radians(light.sun_elevation_deg), np.radians(light.sun_azimuth_deg)
        sun_dir = np.array((np.cos(el) * np.sin(az), np.sin(el), np.cos(el) * np.cos(az)))
        sky = np.array(light.sky_colour, np.float64)
        ambient = light.ambient * (0.65 + 0.35 * sky / max(sky.max(), 1e-6))
        rain = scene.weather.rain
        haze_rgb = np.full(3, 0.55 * (light.ambient + 0.3 * light.sun))
        return cls(sun_dir, light.sun * np.array(light.sun_colour), ambient,
                   sky * (0.55 + 0.35 * light.ambient + 0.25 * light.sun), haze_rgb, 0.55 * rain, rain)


@dataclass
class Background:
    """Static per-pixel layers of one view (flat ``H*W`` arrays)."""

    depth: np.ndarray     # float64, inf for sky and invalid pixels
    kind: np.ndarray      # uint8 SKY / GROUND / BUILDING
    hit_xz: np.ndarray    # float32 (N, 2) world hit point (NaN for sky)
    ambient: np.ndarray   # float32 (N, 3) radiance without direct sun (incl. vignetting and haze)
    sun: np.ndarray       # float32 (N, 3) direct-sun radiance (0 in building shadows)
    vignette: np.ndarray  # float32 (N,)


def _slab(origin: np.ndarray, dirs: np.ndarray, b: Building) -> tuple[np.ndarray, np.ndarray]:
    lo = np.array((b.x0, 0.0, b.z0))
    hi = np.array((b.x1, b.height, b.z1))
    safe = np.where(np.abs(dirs) < 1e-9, 1e-9, dirs)
    inv = 1.0 / safe
    t1, t2 = (lo - origin) * inv, (hi - origin) * inv
    tmin, tmax = np.minimum(t1, t2), np.maximum(t1, t2)
    axis = np.argmax(tmin, axis=1)
    t_near = np.take_along_axis(tmin, axis[:, None], axis=1)[:, 0]
    hit = (t_near <= tmax.min(axis=1)) & (t_near > 1e-6)
    return np.where(hit, t_near, np.inf), axis


def _building_points(b: Building) -> np.ndarray:
    return box_points((b.x0, 0.0, b.z0), (b.x1, b.height, b.z1), n=9)


def facade_albedo(b: Building, points: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Facade colour with rows of dark windows (shop windows on the ground floor) at wall hits."""
    along = np.where(axis == 0, points[:, 2], points[:, 0])
    y = points[:, 1]
    out = np.empty((len(points), 3), np.float32)
    out[:] = b.colour
    upper = (y > 3.6) & ((y % 3.2) > 1.0) & ((y % 3.2) < 2.3) & ((along % 4.0) > 1.0) & ((along % 4.0) < 3.0)
    shop = (y > 0.5) & (y < 2.8) & ((along % 6.0) > 0.8) & ((along % 6.0) < 5.2)
    out[upper | shop] = WINDOW
    out[axis == 1] = (0.25, 0.25, 0.26)
    return out


def render_background(view: RayView, rig: CameraRig, rotation: np.ndarray, site: Intersection, light: Lighting,
                      vignetting: float = 0.0) -> Background:
    """Trace the static scene for every pixel of ``view`` with camera-to-world ``rotation``."""
    n = view.size
    dirs_w = rotate(view.dirs, rotation)
    origin = rig.centre
    depth = np.full(n, np.inf)
    kind = np.zeros(n, np.uint8)
    valid = view.valid
    down = valid & (dirs_w[:, 1] < -1e-9)
    depth[down] = -origin[1] / dirs_w[down, 1]
    kind[down] = GROUND
    axis_of = np.zeros(n, np.int64)
    owner = np.full(n, -1, np.int64)
    for i, b in enumerate(site.buildings):
        idx = view.pixels_in(rig.to_camera(_building_points(b), rotation))
        if idx.size == 0:
            continue
        t, axis = _slab(origin, dirs_w[idx], b)
        nearer = t < depth[idx]
        sel = idx[nearer]
        depth[sel] = t[nearer]
        kind[sel] = BUILDING
        axis_of[sel] = axis[nearer]
        owner[sel] = i
    surface = kind != SKY
    points = origin + depth[surface, None] * dirs_w[surface]
    hit_xz = np.full((n, 2), np.nan, np.float32)
    hit_xz[surface] = points[:, [0, 2]]
    albedo = np.zeros((n, 3), np.float32)
    lambert = np.zeros(n, np.float32)
    ground = kind == GROUND
    albedo[ground] = site.ground_albedo(hit_xz[ground, 0], hit_xz[ground, 1], wet=light.wet)
    lambert[ground] = max(light.sun_dir[1], 0.0)
    for i, b in enumerate(site.buildings):
        sel = np.flatnonzero(owner == i)
        if sel.size == 0:
            continue
        p = origin + depth[sel, None] * dirs_w[sel]
        ax = axis_of[sel]
        albedo[sel] = facade_albedo(b, p, ax)
        normal = np.zeros((sel.size, 3))
        centre = np.array(((b.x0 + b.x1) / 2, b.height / 2, (b.z0 + b.z1) / 2))
        rows = np.arange(sel.size)
        normal[rows, ax] = np.sign(p[rows, ax] - centre[ax])
        lambert[sel] = np.clip(dot3(normal, light.sun_dir), 0.0, None)
    lit = unshadowed(origin + np.nan_to_num(depth)[:, None] * dirs_w, surface & (lambert > 0), site, light.sun_dir)
    lambert[~lit] = 0.0
    vignette = vignette_of(view, vignetting)
    haze = np.zeros(n, np.float32)
    if light.haze > 0:
        haze = (light.haze * (1.0 - np.exp(-np.nan_to_num(depth, posinf=1e6) / _HAZE_RANGE_M))).astype(np.float32)
    ambient = albedo * light.ambient_rgb.astype(np.float32)
    if light.wet > 0:
        ambient[ground] += (0.12 * light.wet * light.sky_rgb).astype(np.float32)
    sun = albedo * (lambert[:, None] * light.sun_rgb.astype(np.float32))
    sky = valid & ~surface
    elevation = np.clip(dirs_w[sky, 1], 0.0, 1.0)[:, None]
    ambient[sky] = (light.sky_rgb * (1.15 - 0.4 * elevation)).astype(np.float32)
    keep = (1.0 - haze)[:, None]
    ambient = ambient * keep + haze[:, None] * light.haze_rgb.astype(np.float32)
    sun = sun * keep
    ambient *= vignette[:, None]
    sun *= vignette[:, None]
    ambient[~valid] = 0.0
    sun[~valid] = 0.0
    return Background(depth, kind, hit_xz, ambient.astype(np.float32), sun.astype(np.float32), vignette)


def vignette_of(view: RayView, strength: float) -> np.ndarray:
    """Lens fall-off ``1 − k·(θ/100°)³`` by angle ``θ`` from the nearer lens axis (RECON), ``(N,)``.

    A single fisheye lens (``view.off_axis`` given) falls off as ``1 − k·(θ/θmax)³`` instead.
    """
    if strength <= 0:
        return np.ones(view.size, np.float32)
    if view.off_axis is not None:
        return (1.0 - strength * np.clip(view.off_axis, 0, 1) ** 3).astype(np.float32)
    theta = np.arccos(np.clip(np.abs(view.dirs[:, 2]), 0.0, 1.0)) / np.radians(100.0)
    return (1.0 - strength * np.clip(theta, 0, 1) ** 3).astype(np.float32)


def resample_background(panorama: Background, pano_size: tuple[int, int], view: RayView, rotation: np.ndarray,
                        vignette: np.ndarray) -> Background:
    """The background of ``view`` under camera-to-world ``rotation``, looked up in a world-frame panorama.

    A swaying camera only rotates about its centre, so every static layer is a function
    of the world direction alone: each pixel samples the panorama (rendered once at a
    finer angular resolution by :func:`render_background` with the identity rotation)
    at its rotated ray — radiance bilinearly, depth, kind and hit point from the nearest
    sample. Used for the ``wind`` preset ([S2] moving camera).
    """
    w, h = pano_size
    u, v = direction_to_erp(rotate(view.dirs, rotation), pano_size)
    shape = view.shape
    map_x = u.reshape(shape).astype(np.float32)
    map_y = v.reshape(shape).astype(np.float32)

    def sample(layer: np.ndarray, channels: int, interp: int) -> np.ndarray:
        img = layer.reshape(h, w, channels) if channels > 1 else layer.reshape(h, w)
        out = cv2.remap(img, map_x, map_y, interp, borderMode=cv2.BORDER_WRAP)
        return out.reshape(view.size, channels) if channels > 1 else out.reshape(view.size)

    ambient = sample(panorama.ambient, 3, cv2.INTER_LINEAR) * vignette[:, None]
    sun = sample(panorama.sun, 3, cv2.INTER_LINEAR) * vignette[:, None]
    depth = sample(panorama.depth.astype(np.float32), 1, cv2.INTER_NEAREST).astype(np.float64)
    kind = sample(panorama.kind, 1, cv2.INTER_NEAREST)
    hit_xz = sample(panorama.hit_xz, 2, cv2.INTER_NEAREST)
    invalid = ~view.valid
    ambient[invalid] = 0.0
    sun[invalid] = 0.0
    depth[invalid] = np.inf
    kind[invalid] = SKY
    return Background(depth, kind, hit_xz, ambient, sun, vignette)


def unshadowed(points: np.ndarray, candidates: np.ndarray, site: Intersection, sun_dir: np.ndarray) -> np.ndarray:
    """False for candidate surface points whose ray towards the sun hits a building."""
    lit = np.ones(len(points), bool)
    idx_all = np.flatnonzero(candidates)
    if idx_all.size == 0:
        return lit
    p_all = points[idx_all]
    horiz = sun_dir[[0, 2]] / max(sun_dir[1], 1e-3)
    for b in site.buildings:
        reach = b.height * horiz  # shadow of the roof edge is displaced by -reach on the ground
        x_lo, x_hi = min(b.x0, b.x0 - reach[0]), max(b.x1, b.x1 - reach[0])
        z_lo, z_hi = min(b.z0, b.z0 - reach[1]), max(b.z1, b.z1 - reach[1])
        near = ((p_all[:, 0] >= x_lo - 0.1) & (p_all[:, 0] <= x_hi + 0.1) & (p_all[:, 2] >= z_lo - 0.1)
                & (p_all[:, 2] <= z_hi + 0.1) & (p_all[:, 1] < b.height) & lit[idx_all])
        if not near.any():
            continue
        sel = np.flatnonzero(near)
        origins = p_all[sel] + 1e-3 * sun_dir
        t, _ = _slab_many(origins, sun_dir, b)
        lit[idx_all[sel[np.isfinite(t)]]] = False
    return lit


def _slab_many(origins: np.ndarray, direction: np.ndarray, b: Building) -> tuple[np.ndarray, np.ndarray]:
    lo = np.array((b.x0, 0.0, b.z0))
    hi = np.array((b.x1, b.height, b.z1))
    safe = np.where(np.abs(direction) < 1e-9, 1e-9, direction)
    inv = 1.0 / safe
    t1, t2 = (lo - origins) * inv, (hi - origins) * inv
    tmin, tmax = np.minimum(t1, t2).max(axis=1), np.maximum(t1, t2).min(axis=1)
    hit = (tmin <= tmax) & (tmax > 1e-6)
    return np.where(hit, np.maximum(tmin, 0.0), np.inf), tmax
