"""Per-frame rendering: dual-fisheye pixels and the ERP ground-truth buffers.

Each frame starts from the static :class:`~omnibench.clips.synth.background.Background`
(``A + c·S``: ambient plus direct sun times the moving cloud factor), then for all actors
at once (only inside their projected footprints, :meth:`RayView.pixels_in_many`; the ray
tests of every actor of a view in one compiled loop, :mod:`~omnibench.clips.synth.tracing`):

1. cast shadow: ground pixels whose ray towards the sun hits an actor lose the direct sun
   (hard shadows, [P] Sec. V sunny scenes);
2. body: the actors' solids are ray-traced, depth-tested against the background and each
   other (the nearest hit shows; on a tie the actor listed first), and Lambert-shaded.

The same two steps run on the ERP reference view at ``erp_size``, where they fill an id
buffer (which actor each pixel shows) and a shadow flag instead of colours: the ground
truth is read from there exactly. Finally exposure, illumination drift, rain streaks and
sensor noise turn radiance into an 8-bit BGR frame: a :class:`~omnibench.clips.packed.noise.SensorFrame`
holding the noise-free frame, the last deterministic stage, and its window of the clip's
noise bank (:mod:`~omnibench.clips.synth.sensor`; ``docs/frames.md``). :meth:`FrameRenderer.frame_conditions`
records how fast the light on the ground changes, frame by frame (lighting events,
:mod:`~omnibench.clips.synth.lightmeter`). Actors that have not moved since the
previous frame reuse their ray results (:mod:`~omnibench.clips.synth.stillcache`; exact
with a fixed camera).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.ndimage import gaussian_filter

from omnibench.clips.model import FrameConditions
from omnibench.clips.packed.noise import SensorFrame
from omnibench.clips.synth.background import (
    GROUND,
    Background,
    Lighting,
    render_background,
    resample_background,
    vignette_of,
)
from omnibench.clips.synth.layout import Intersection
from omnibench.clips.synth.lightmeter import GroundLightMeter
from omnibench.clips.synth.rig import CameraRig
from omnibench.clips.synth.sensor import SensorNoise
from omnibench.clips.synth.shapes import Pose
from omnibench.clips.synth.spec import SceneSpec
from omnibench.clips.synth.stillcache import StillActors, split_by_owner
from omnibench.clips.synth.tracing import ActorTable, pack_shape
from omnibench.clips.synth.traffic import Track
from omnibench.clips.synth.views import FootprintWindows, RayView, box_points, dot3, rotate

ROI_MAX_ELEVATION_DEG = 10.0
_CLOUD_TEXTURE_PX = 512
_CLOUD_M_PER_PX = 1.0
_NO_HIT = np.iinfo(np.int64).max  # empty slot of the depth-test scratch buffers
_PANORAMA_SCALE = 2  # world-frame background of a swaying camera: twice the ERP reference resolution


@dataclass
class ActorHits:
    """Where one actor is in the ERP reference view of one frame."""

    track: Track
    index: int
    full_pixels: np.ndarray  # flat ERP indices of every pixel of the actor, ignoring occluders
    footprint: np.ndarray    # flat ERP indices searched (contains the visible pixels)


@dataclass
class RenderedFrame:
    """One rendered frame: the dual-fisheye image at the sensor, the ERP id buffer and shadow flags."""

    sensor: SensorFrame | None  # noise-free frame and noise window; None when rendered for the ground truth only
    ids: np.ndarray     # int32 (He*We,), 0 = background, i+1 = actors[i]
    shadow: np.ndarray  # bool (He*We,), ground pixel in an actor's cast shadow
    actors: list[ActorHits]

    @property
    def image(self) -> np.ndarray | None:
        """The frame the detectors see: ``uint8`` ``(H, W, 3)`` BGR with sensor noise; None for the ground truth only."""
        return self.sensor.image if self.sensor is not None else None


class CloudField:
    """Moving cloud shadows on the ground: a smooth periodic texture drifting with the wind."""

    def __init__(self, rng: np.random.Generator, strength: float, speed_mps: float) -> None:
        noise = rng.standard_normal((_CLOUD_TEXTURE_PX, _CLOUD_TEXTURE_PX)).astype(np.float32)
        tex = gaussian_filter(noise, 18.0, mode="wrap")
        tex = (tex - tex.mean()) / (tex.std() + 1e-9)
        cover = 1.0 / (1.0 + np.exp(-(tex - 0.4) / 0.25))  # ~35 % cover, soft edges
        self.texture = (1.0 - strength * cover).astype(np.float32)
        self._tiled = np.tile(self.texture, (2, 2))
        angle = rng.uniform(0, 2 * math.pi)
        self.velocity = speed_mps * np.array((math.cos(angle), math.sin(angle)))

    def static_maps(self, hit_xz: np.ndarray, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, tuple[int, int]]:
        """Texture coordinates of world hit points at ``t = 0``, at 1/4 resolution (clouds are smooth)."""
        h, w = shape
        xz = (np.nan_to_num(hit_xz) / _CLOUD_M_PER_PX) % _CLOUD_TEXTURE_PX
        small = (w // 4, h // 4)
        map_x = cv2.resize(xz[:, 0].reshape(shape).astype(np.float32), small, interpolation=cv2.INTER_NEAREST)
        map_y = cv2.resize(xz[:, 1].reshape(shape).astype(np.float32), small, interpolation=cv2.INTER_NEAREST)
        return map_x + _CLOUD_TEXTURE_PX, map_y + _CLOUD_TEXTURE_PX, (w, h)

    def factor(self, maps: tuple[np.ndarray, np.ndarray, tuple[int, int]], t: float) -> np.ndarray:
        """Sun factor ``(H*W,)`` in ``(0, 1]`` at the pixels of ``maps`` at time ``t``."""
        off = (self.velocity * t / _CLOUD_M_PER_PX) % _CLOUD_TEXTURE_PX
        small = cv2.remap(self._tiled, maps[0] - np.float32(off[0]), maps[1] - np.float32(off[1]),
                          cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        return cv2.resize(small, maps[2], interpolation=cv2.INTER_LINEAR).reshape(-1)

    def sample(self, xz: np.ndarray, t: float) -> np.ndarray:
        """Sun factor ``(N,)`` at world ground points ``xz`` (N, 2) at time ``t`` (bilinear, as :meth:`factor`)."""
        off = (self.velocity * t / _CLOUD_M_PER_PX) % _CLOUD_TEXTURE_PX
        tex = (np.nan_to_num(xz) / _CLOUD_M_PER_PX) % _CLOUD_TEXTURE_PX + _CLOUD_TEXTURE_PX
        map_x = (tex[:, 0] - off[0]).astype(np.float32)[None, :]
        map_y = (tex[:, 1] - off[1]).astype(np.float32)[None, :]
        return cv2.remap(self._tiled, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)[0]

    def at(self, x: float, z: float, t: float) -> float:
        """Sun factor at one ground point."""
        off = self.velocity * t
        i = int(((z - off[1]) / _CLOUD_M_PER_PX) % _CLOUD_TEXTURE_PX)
        j = int(((x - off[0]) / _CLOUD_M_PER_PX) % _CLOUD_TEXTURE_PX)
        return float(self.texture[i, j])


class FrameRenderer:
    """Render frames of one clip.

    Parameters
    ----------
    scene : SceneSpec
        The scene.
    site : Intersection
        Layout with buildings.
    rig : CameraRig
        Camera mounting.
    fisheye_view, erp_view : RayView
        Pixel rays of the output frame and of the reference frame of the ground truth (the
        ERP image for the THETA; the output frame itself for a single fisheye lens).
    rng : numpy.random.Generator
        Draws the cloud texture, drift phases and sensor noise seeds.
    """

    def __init__(self, scene: SceneSpec, site: Intersection, rig: CameraRig, fisheye_view: RayView,
                 erp_view: RayView, rng: np.random.Generator) -> None:
        self.scene, self.site, self.rig = scene, site, rig
        self.df, self.erp = fisheye_view, erp_view
        self.light = Lighting.from_scene(scene)
        self.shadows = scene.lighting.sun > 0.05
        self.clouds = (CloudField(rng, scene.lighting.cloud_shadows, scene.lighting.cloud_speed_mps)
                       if scene.lighting.cloud_shadows > 0 else None)
        self.drift_phase = rng.uniform(0, 2 * math.pi, 2)
        self.noise_seed = int(rng.integers(2**31 - 1))
        self.noise = SensorNoise(self.noise_seed, scene.sensor.noise_sigma, fisheye_view.shape)
        self.rain_seed = int(rng.integers(2**31 - 1))
        _, lat = _erp_latitudes(erp_view)
        self.roi = (lat <= math.radians(ROI_MAX_ELEVATION_DEG)) & erp_view.valid  # a fisheye's rim is outside
        self._static: tuple | None = None
        self._panorama: Background | None = None
        self._samples: dict[int, np.ndarray] = {}  # per track: footprint sample points in the actor frame
        self._packed: dict[int, np.ndarray] = {}   # per track: its solids packed for ActorTable
        self._rgb: np.ndarray | None = None  # radiance buffer of the dual-fisheye frame
        #: ray results of actors that did not move since the last frame (a fixed camera only)
        self.still = StillActors(enabled=not rig.sways)
        self._scratches: dict[int, np.ndarray] = {}  # per image size: depth-test buffer (_nearest_hits)
        self._vignette: np.ndarray | None = None
        self._buildings_lo = np.array([(b.x0, 0.0, b.z0) for b in site.buildings])
        self._buildings_hi = np.array([(b.x1, b.height, b.z1) for b in site.buildings])

    # -- static layers -----------------------------------------------------------------
    def _layers(self, t: float) -> tuple:
        """Rotation, world rays and background of both views (cached unless the camera sways)."""
        rotation = self.rig.rotation(t)
        if self._static is not None and not self.rig.sways:
            return (rotation, *self._static)
        if self.rig.sways:
            pano_size = (_PANORAMA_SCALE * self.erp.shape[1], _PANORAMA_SCALE * self.erp.shape[0])
            if self._panorama is None:
                pano = RayView.erp(pano_size)
                self._panorama = render_background(pano, self.rig, np.eye(3), self.site, self.light, 0.0)
                self._vignette = vignette_of(self.df, self.scene.sensor.vignetting)
            bg_df = resample_background(self._panorama, pano_size, self.df, rotation, self._vignette)
            bg_erp = resample_background(self._panorama, pano_size, self.erp, rotation,
                                         np.ones(self.erp.size, np.float32))
        else:
            bg_df = render_background(self.df, self.rig, rotation, self.site, self.light, self.scene.sensor.vignetting)
            bg_erp = render_background(self.erp, self.rig, rotation, self.site, self.light, 0.0)
        maps = self.clouds.static_maps(bg_df.hit_xz, self.df.shape) if self.clouds is not None else None
        layers = (rotate(self.df.dirs, rotation), bg_df, rotate(self.erp.dirs, rotation), bg_erp, maps)
        if not self.rig.sways:
            self._static = layers
        return (rotation, *layers)

    def drift(self, t: float) -> float:
        """Global illumination factor at ``t`` (clouds thickening and thinning, [P] Sec. V cloudy)."""
        amp = self.scene.lighting.drift
        if amp <= 0:
            return 1.0
        w = 2 * math.pi / self.scene.lighting.drift_period_s
        return 1.0 + amp * (0.65 * math.sin(w * t + self.drift_phase[0])
                            + 0.35 * math.sin(2.7 * w * t + self.drift_phase[1]))

    def frame_conditions(self, num_frames: int) -> FrameConditions:
        """Per-frame light change of the ground and lighting events (:mod:`~omnibench.clips.synth.lightmeter`)."""
        bg_erp = self._layers(0.0)[4]
        meter = GroundLightMeter(bg_erp, self.drift, self.clouds.sample if self.clouds is not None else None)
        return meter.conditions(num_frames, self.scene.fps)

    # -- one frame ---------------------------------------------------------------------
    def render(self, frame_index: int, tracks: list[Track], truth_only: bool = False) -> RenderedFrame:
        """Render frame ``frame_index`` with the actors ``tracks`` (those alive in that frame).

        ``truth_only`` skips the dual-fisheye image and the shadow flags: the id buffer (and
        so the objects' ground truth) is the same, at a fraction of the cost (summaries).
        """
        t = frame_index / self.scene.fps
        rotation, dirs_df, bg_df, dirs_erp, bg_erp, maps = self._layers(t)
        rgb = None
        if not truth_only:
            cloud = self.clouds.factor(maps, t) if self.clouds is not None else None
            if self._rgb is None or self._rgb.shape != bg_df.sun.shape:
                self._rgb = np.empty_like(bg_df.sun)
            rgb = self._rgb  # reused frame to frame: the sensor step copies it into the 8-bit image
            if cloud is not None:
                np.multiply(bg_df.sun, cloud[:, None], out=rgb)
                rgb += bg_df.ambient
            else:  # the same float32 sum as copying the sun part and adding the ambient, in one pass
                np.add(bg_df.sun, bg_df.ambient, out=rgb)
        ids = np.zeros(self.erp.size, np.int32)
        shadow = np.zeros(self.erp.size, bool)
        poses = [_pose_at(tr, frame_index) for tr in tracks]
        table = ActorTable([tr.body.shape for tr in tracks], [self._packed_shape(tr) for tr in tracks], poses)
        body = self._body_points(tracks, table)
        self.still.next_frame()
        if self.shadows and not truth_only and tracks:
            shadow_points = self._shadow_points(body)
            around = self._around_foot(tracks, table, shadow=True)
            for view, bg, is_erp in ((self.df, bg_df, False), (self.erp, bg_erp, True)):
                blocked = self._shadowed(view, bg, "shadow-erp" if is_erp else "shadow-df", tracks, poses, table,
                                         shadow_points, around, rotation)
                if is_erp:
                    shadow[blocked] = True
                else:
                    rgb[blocked] = np.take(bg_df.ambient, blocked, axis=0)
        hits: list[ActorHits] = []
        if tracks:
            around = self._around_foot(tracks, table)
            if not truth_only:
                idx, owner, tt, normal, albedo = self._traced(self.df, "body-df", tracks, poses, table, body, around,
                                                              rotation, dirs_df, surfaces=True)
                sel = _nearest_hits(idx, owner, tt, bg_df.depth, self._scratch(bg_df.depth.size))
                pix = idx[sel]
                rgb[pix] = self._shade(owner[sel], tracks, poses, np.take(normal, sel, axis=0), np.take(albedo, sel, axis=0),
                                       bg_df.vignette[pix], t)
            idx_e, owner_e, tt_e = self._traced(self.erp, "body-erp", tracks, poses, table, body, around, rotation,
                                                dirs_erp, surfaces=False)
            sel = _nearest_hits(idx_e, owner_e, tt_e, bg_erp.depth, self._scratch(bg_erp.depth.size))
            ids[idx_e[sel]] = owner_e[sel] + 1
            full = np.isfinite(tt_e)
            bounds = np.searchsorted(owner_e, np.arange(len(tracks) + 1))
            for i, tr in enumerate(tracks):
                a, b = bounds[i], bounds[i + 1]
                if a < b and full[a:b].any():
                    hits.append(ActorHits(tr, i + 1, idx_e[a:b][full[a:b]], idx_e[a:b]))
        sensor = self._sensor(rgb, frame_index, t) if rgb is not None else None
        return RenderedFrame(sensor, ids, shadow, hits)

    def _shadowed(self, view: RayView, bg: Background, part: str, tracks: list[Track], poses: list[Pose],
                  table: ActorTable, points: np.ndarray, around: np.ndarray, rotation: np.ndarray) -> np.ndarray:
        """Ground pixels of ``view`` in some actor's cast shadow (still actors' from the last frame)."""
        fresh, kept = self.still.lookup(part, tracks, poses)
        new: dict[int, tuple[np.ndarray, ...]] = {}
        if fresh.size:
            idx, sub = view.pixels_in_many(self._windows(points[fresh], around[fresh], rotation, view.index_size))
            on_ground = bg.kind[idx] == GROUND
            idx, owner = idx[on_ground], fresh[sub[on_ground]]
            ground = np.zeros((idx.size, 3), np.float32)
            ground[:, 0], ground[:, 2] = bg.hit_xz[idx, 0], bg.hit_xz[idx, 1]
            blocked = table.blocks(ground, owner, self.light.sun_dir)
            new = split_by_owner(owner[blocked], fresh, idx[blocked])
            self.still.store(part, tracks, poses, new)
        return np.concatenate([np.empty(0, np.int64)] + [v[0] for v in (*kept.values(), *new.values())])

    def _traced(self, view: RayView, part: str, tracks: list[Track], poses: list[Pose], table: ActorTable,
                points: np.ndarray, around: np.ndarray, rotation: np.ndarray, dirs: np.ndarray, surfaces: bool
                ) -> tuple[np.ndarray, ...]:
        """Footprint pixels of every actor in ``view`` (grouped by actor) with their ray hits.

        Returns pixels, actor, distance and, with ``surfaces``, world normal and albedo; still
        actors' from the last frame.
        """
        fresh, kept = self.still.lookup(part, tracks, poses)
        new: dict[int, tuple[np.ndarray, ...]] = {}
        if fresh.size:
            idx, sub = view.pixels_in_many(self._windows(points[fresh], around[fresh], rotation, view.index_size))
            owner = fresh[sub]
            hit = table.trace(self.rig.centre, owner, np.take(dirs, idx, axis=0), surfaces=surfaces)
            new = split_by_owner(owner, fresh, idx, *(hit if surfaces else hit[:1]))
            self.still.store(part, tracks, poses, new)
        per_actor = [kept[i] if i in kept else new[i] for i in range(len(tracks))]
        columns = list(zip(*per_actor, strict=True))
        owner = np.repeat(np.arange(len(tracks)), [len(v[0]) for v in per_actor])
        return (np.concatenate(columns[0]), owner, *(np.concatenate(c) for c in columns[1:]))

    def _shade(self, owner: np.ndarray, tracks: list[Track], poses: list[Pose], normal: np.ndarray,
               albedo: np.ndarray, vignette: np.ndarray, t: float) -> np.ndarray:
        """Lambert shading of actor pixels (actor ``owner[i]`` at pixel ``i``), haze and vignetting."""
        light = self.light
        shown = np.unique(owner)
        sun_vis = np.zeros(len(tracks))
        sun_vis[shown] = [self._actor_sun(poses[a], tracks[a], t) for a in shown]
        lambert = np.clip(dot3(normal, light.sun_dir), 0.0, None)[:, None]
        out = albedo * (light.ambient_rgb + sun_vis[owner, None] * lambert * light.sun_rgb)
        if light.haze > 0:
            k = np.zeros(len(tracks))
            k[shown] = [light.haze * (1.0 - math.exp(-math.hypot(poses[a].x - self.rig.foot[0],
                                                                  poses[a].z - self.rig.foot[1]) / 70.0))
                        for a in shown]
            out = out * (1 - k[owner, None]) + k[owner, None] * light.haze_rgb
        return (out * vignette[:, None]).astype(np.float32)

    def _actor_sun(self, pose: Pose, track: Track, t: float) -> float:
        """Direct-sun visibility of an actor: building shadow at its centre times the cloud factor."""
        if self.scene.lighting.sun <= 0:
            return 0.0
        height = track.body.shape.bounds[4]
        origin = np.array((pose.x, 0.5 * height, pose.z))
        sun = self.light.sun_dir
        inv = 1.0 / np.where(np.abs(sun) < 1e-9, 1e-9, sun)
        t1, t2 = (self._buildings_lo - origin) * inv, (self._buildings_hi - origin) * inv
        t_in = np.minimum(t1, t2).max(axis=1)
        t_out = np.maximum(t1, t2).min(axis=1)
        vis = 0.0 if bool(np.any((t_in <= t_out) & (t_out > 0))) else 1.0
        if self.clouds is not None:
            vis *= self.clouds.at(pose.x, pose.z, t)
        return vis

    def _scratch(self, size: int) -> np.ndarray:
        buf = self._scratches.get(size)
        if buf is None:
            buf = self._scratches[size] = np.full(size, _NO_HIT, np.int64)
        return buf

    def _packed_shape(self, track: Track) -> np.ndarray:
        packed = self._packed.get(track.track_id)
        if packed is None:
            packed = self._packed[track.track_id] = pack_shape(track.body.shape)
        return packed

    def _body_points(self, tracks: list[Track], table: ActorTable) -> np.ndarray:
        """World sample points ``(A, P, 3)`` of every actor's bounding box (footprint samples)."""
        local = np.stack([self._local_samples(tr) for tr in tracks]) if tracks else np.zeros((0, 1, 3))
        s, c = table.sin[:, None, None], table.cos[:, None, None]
        fwd = np.concatenate([s, np.zeros_like(s), c], axis=2)
        right = np.concatenate([c, np.zeros_like(s), -s], axis=2)
        base = np.stack([table.x, np.zeros(table.count), table.z], axis=1)[:, None, :]
        return base + local[..., :1] * fwd + local[..., 2:3] * right + local[..., 1:2] * np.array((0.0, 1.0, 0.0))

    def _local_samples(self, track: Track) -> np.ndarray:
        local = self._samples.get(track.track_id)
        if local is None:
            f0, f1, r0, r1, top = track.body.shape.bounds
            local = self._samples[track.track_id] = box_points((f0, 0.0, r0), (f1, top, r1), n=5)
        return local

    def _shadow_points(self, body: np.ndarray) -> np.ndarray:
        """Footprint samples of the actors' cast shadows: their ground points and their shadow on the ground."""
        s = self.light.sun_dir
        ground = body - (body[..., 1:2] / max(s[1], 1e-3)) * s
        return np.concatenate([body[:, body[0, :, 1] == 0.0], ground], axis=1)

    def _around_foot(self, tracks: list[Track], table: ActorTable, shadow: bool = False) -> np.ndarray:
        """Per actor: True when it (or its shadow) covers the ground within 0.3 m of the camera's foot.

        Only then can it surround the camera's vertical axis and span every ERP longitude.
        """
        f0, f1, r0, r1, top = (b[:, None] for b in table.bounds.T)
        rel_x, rel_z = self.rig.foot[0] - table.x, self.rig.foot[1] - table.z
        lam = np.linspace(0.0, 1.0, 11) if shadow else np.zeros(1)
        reach = -(self.light.sun_dir / max(self.light.sun_dir[1], 1e-3))
        px = rel_x[:, None] - lam * (top * reach[0] if shadow else 0.0)
        pz = rel_z[:, None] - lam * (top * reach[2] if shadow else 0.0)
        s, c = table.sin[:, None], table.cos[:, None]
        pf, pr = px * s + pz * c, px * c - pz * s
        inside = (pf >= f0 - 0.3) & (pf <= f1 + 0.3) & (pr >= r0 - 0.3) & (pr <= r1 + 0.3)
        return inside.any(axis=1)

    def _windows(self, points: np.ndarray, around_foot: np.ndarray, rotation: np.ndarray, size: tuple[int, int]
                 ) -> FootprintWindows:
        """Footprint windows of world sample points ``(A, P, 3)`` on an index grid of ``size``."""
        cam = self.rig.to_camera(points.reshape(-1, 3), rotation).reshape(points.shape)
        return FootprintWindows(cam, around_foot, size)

    def _sensor(self, rgb: np.ndarray, frame_index: int, t: float) -> SensorFrame:
        """Rain streaks, exposure and drift gain, 8-bit BGR (saturating), then the frame's sensor-noise window.

        Vignetting is already in the radiance (:mod:`~omnibench.clips.synth.background`).
        The 8-bit frame before the noise is the last deterministic stage: the packed frame
        store keeps it and adds the noise back on reading (``docs/frames.md``).
        """
        h, w = self.df.shape
        img = rgb.reshape(h, w, 3)
        if self.scene.weather.rain > 0:
            self._rain(img, frame_index)
        gain = 255.0 * self.scene.sensor.exposure * self.drift(t)
        clean = cv2.cvtColor(cv2.convertScaleAbs(img, alpha=gain), cv2.COLOR_RGB2BGR)
        return self.noise.frame(clean, frame_index)

    def _rain(self, img: np.ndarray, frame_index: int) -> None:
        rain = self.scene.weather.rain
        h, w = self.df.shape
        rng = np.random.default_rng((self.rain_seed, frame_index))
        n = int(350 * rain)
        layer = np.zeros((h, w), np.float32)
        start = np.stack([rng.uniform(0, w, n), rng.uniform(0, h, n)], axis=1)
        lengths = rng.uniform(6, 18, n)
        angles = np.radians(rng.normal(100.0, 4.0, n))
        end = start + lengths[:, None] * np.stack([np.cos(angles), np.sin(angles)], axis=1)
        segments = np.stack([start, end], axis=1).round().astype(np.int32)
        cv2.polylines(layer, list(segments), False, 1.0, 1, cv2.LINE_AA)
        layer *= self.df.valid.reshape(h, w)
        alpha = (0.3 * layer)[..., None]
        img *= 1.0 - alpha
        img += alpha * (215.0 / (255.0 * self.scene.sensor.exposure))


def _nearest_hits(pixels: np.ndarray, owner: np.ndarray, t: np.ndarray, depth: np.ndarray,
                  scratch: np.ndarray) -> np.ndarray:
    """Positions of the hits that a pixel shows (``depth``: the background's distances, not modified).

    A hit is shown when it is nearer than the background and than every other actor's hit
    on the same pixel; on a tie the actor listed first wins (a depth test run actor by
    actor in list order gives the same). ``pixels`` and ``owner`` give each hit's pixel and
    actor (an actor's pixels are distinct). ``scratch`` is an int64 array of ``depth.size``
    holding ``_NO_HIT`` everywhere; it is left so.
    """
    candidates = np.flatnonzero(t < depth[pixels])
    pix = pixels[candidates]
    # distance then actor in one integer: positive float32 bit patterns sort like the floats
    key = (t[candidates].view(np.int32).astype(np.int64) << 32) | owner[candidates]
    np.minimum.at(scratch, pix, key)
    shown = candidates[scratch[pix] == key]
    scratch[pix] = _NO_HIT
    return shown


def _pose_at(track: Track, frame_index: int) -> Pose:
    j = frame_index - track.first_frame
    return Pose(float(track.x[j]), float(track.z[j]), float(track.heading[j]))


def _erp_latitudes(view: RayView) -> tuple[np.ndarray, np.ndarray]:
    from omnibench.camera.erp import direction_to_lonlat

    return direction_to_lonlat(view.dirs)
