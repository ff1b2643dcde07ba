"""Batched ray tests (``tracing.ActorTable``) against the per-actor solids, and footprints.

The batched path must reproduce :meth:`ActorShape.trace` and :meth:`ActorShape.blocks`
bit for bit (the generator's output is unchanged by the batching), and an actor's
footprint (:meth:`RayView.pixels_in_many`) must contain every pixel whose ray hits it.
"""

from __future__ import annotations

import numpy as np
import pytest

from omnibench.clips.synth.actors import make_cyclist, make_pedestrian, make_vehicle, make_wheeled
from omnibench.clips.synth.render import _NO_HIT, _nearest_hits
from omnibench.clips.synth.shapes import Pose
from omnibench.clips.synth.tracing import ActorTable, pack_shape
from omnibench.clips.synth.views import FootprintWindows, RayView, box_points

CAMERA = np.array((-8.0, 3.0, -8.0))
SUN = np.array((0.3, 0.8, 0.52)) / np.linalg.norm((0.3, 0.8, 0.52))


def _actors(seed: int = 3):
    rng = np.random.default_rng(seed)
    bodies = [make_vehicle(rng, "car", 70.0), make_vehicle(rng, "bus", 70.0), make_vehicle(rng, "van", 70.0),
              make_pedestrian(rng), make_cyclist(rng), make_wheeled(rng, "wheelchair"), make_wheeled(rng, "stroller")]
    shapes = [b.shape for b in bodies]
    poses = [Pose(float(rng.uniform(-12, 12)), float(rng.uniform(-12, 12)), float(rng.uniform(0, 2 * np.pi)))
             for _ in shapes]
    return shapes, poses


def _rays_at(poses, origin, n_per_actor, rng):
    """Rays from ``origin`` aimed near each actor (the first actor gets enough rays for bounding-box culling)."""
    owner, dirs = [], []
    for a, pose in enumerate(poses):
        n = 3000 if a == 0 else n_per_actor
        target = np.array((pose.x, 0.0, pose.z)) + rng.normal(0.0, 1.5, (n, 3)) + (0.0, 0.8, 0.0)
        d = target - origin
        dirs.append((d / np.linalg.norm(d, axis=1, keepdims=True)).astype(np.float32))
        owner.append(np.full(n, a))
    return np.concatenate(owner), np.concatenate(dirs)


def test_batched_camera_rays_equal_per_actor_trace():
    shapes, poses = _actors()
    owner, dirs = _rays_at(poses, CAMERA, 700, np.random.default_rng(0))
    table = ActorTable(shapes, [pack_shape(s) for s in shapes], poses)
    t, normal, albedo = table.trace(CAMERA, owner, dirs)
    t_only, none_n, none_a = table.trace(CAMERA, owner, dirs, surfaces=False)
    assert none_n is None and none_a is None
    assert np.array_equal(t, t_only)
    hits = 0
    for a, (shape, pose) in enumerate(zip(shapes, poses, strict=True)):
        mine = owner == a
        ref_t, ref_n, ref_a = shape.trace(pose, CAMERA, dirs[mine])
        assert np.array_equal(t[mine], ref_t)  # float32 distances (the bounded per-actor path widens them)
        hit = np.isfinite(ref_t)
        assert np.array_equal(normal[mine][hit], ref_n[hit])
        assert np.array_equal(albedo[mine][hit], ref_a[hit])
        hits += int(hit.sum())
    assert 0.2 * len(owner) < hits < len(owner)  # the rays both hit and miss


def test_batched_shadow_rays_equal_per_actor_blocks():
    shapes, poses = _actors(seed=8)
    rng = np.random.default_rng(1)
    owner = np.concatenate([np.full(2500 if a == 1 else 400, a) for a in range(len(shapes))])
    centre = np.array([(p.x, 0.0, p.z) for p in poses])[owner]
    ground = (centre - 1.5 * SUN * (1.0, 0.0, 1.0) + rng.normal(0.0, 1.2, (owner.size, 3)) * (1.0, 0.0, 1.0))
    ground = ground.astype(np.float32)
    table = ActorTable(shapes, [pack_shape(s) for s in shapes], poses)
    blocked = table.blocks(ground, owner, SUN)
    for a, (shape, pose) in enumerate(zip(shapes, poses, strict=True)):
        mine = owner == a
        assert np.array_equal(blocked[mine], shape.blocks(pose, ground[mine], SUN))
    assert 0 < blocked.sum() < blocked.size


@pytest.mark.parametrize("view_name", ["erp", "fisheye"])
def test_footprints_hold_every_pixel_the_actor_covers(view_name):
    """Brute force: trace every pixel of a 320x160 image against each actor; all hits lie in its footprint."""
    size = (320, 160)
    if view_name == "erp":
        view = RayView.erp(size)
    else:
        from omnibench.camera.calibration import DualFisheyeCalibration
        view = RayView.fisheye(DualFisheyeCalibration.default(size), size)
    shapes, poses = _actors(seed=11)
    poses[3] = Pose(float(CAMERA[0]) + 0.4, float(CAMERA[2]) + 0.2, 0.3)  # a pedestrian at the camera's foot
    table = ActorTable(shapes, [pack_shape(s) for s in shapes], poses)
    local = np.stack([box_points((b[0], 0.0, b[2]), (b[1], b[4], b[3]), n=5) for b in table.bounds])
    s, c = table.sin[:, None], table.cos[:, None]
    world = np.stack([table.x[:, None] + local[..., 0] * s + local[..., 2] * c, local[..., 1],
                      table.z[:, None] + local[..., 0] * c - local[..., 2] * s], axis=2)
    around = np.zeros(len(shapes), bool)
    around[3] = True
    pixels, owner = view.pixels_in_many(FootprintWindows(world - CAMERA, around, size))
    assert np.all(np.diff(owner) >= 0)
    valid = np.flatnonzero(view.valid)
    for a, (shape, pose) in enumerate(zip(shapes, poses, strict=True)):
        t, _, _ = shape.trace(pose, CAMERA, view.dirs[valid])
        covered = valid[np.isfinite(t)]
        footprint = pixels[owner == a]
        assert covered.size > 0
        assert np.unique(footprint).size == footprint.size
        assert np.isin(covered, footprint).all()
        assert footprint.size < view.size  # a footprint, not the whole image


def test_nearest_hit_wins_and_ties_go_to_the_first_actor():
    depth = np.array([10.0, 10.0, 10.0, np.inf])
    pixels = np.array([0, 1, 2, 0, 1, 3, 2])
    owner = np.array([0, 0, 0, 1, 1, 1, 2])
    t = np.array([5.0, 4.0, 12.0, 3.0, 4.0, 7.0, 9.0], np.float32)
    scratch = np.full(depth.size, _NO_HIT, np.int64)
    shown = _nearest_hits(pixels, owner, t, depth, scratch)
    assert np.all(scratch == _NO_HIT)
    got = {int(pixels[i]): int(owner[i]) for i in shown}
    assert got == {0: 1, 1: 0, 2: 2, 3: 1}  # nearer wins; equal distance: first listed; farther than background: none
    assert len(shown) == 4
