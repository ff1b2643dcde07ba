"""Ground-truth correctness of the synthetic renderer.

A single car in an otherwise empty scene, placed end-on straight ahead of the camera so
that its nearest ground contact is exactly ``d`` metres from the camera foot.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from omnibench.camera.ground import GroundGeometry
from omnibench.clips.synth.actors import make_vehicle
from omnibench.clips.synth.generate import SceneRun
from omnibench.clips.synth.spec import SceneSpec
from omnibench.clips.synth.traffic import Track
from omnibench.clips.synth.truth import LABEL_OBJECT, LABEL_OUTSIDE_ROI, LABEL_SHADOW, label_image, seam_box

ERP = (1280, 640)
EMPTY = {"vehicles_per_min": 0, "pedestrians_per_min": 0, "cyclists_per_min": 0, "wheelchairs_per_min": 0}


def _scene(sun: float = 0.0) -> SceneSpec:
    """Camera over the west sidewalk looking north along it (no buildings in the line of sight)."""
    return SceneSpec(name="test", seconds=0.1, fps=10, frame_size=ERP, erp_size=ERP,
                     camera={"yaw_deg": 0.0, "corner_offset_m": 8.75},
                     lighting={"sun": sun, "ambient": 0.6, "sun_elevation_deg": 35.0, "sun_azimuth_deg": 10.0},
                     traffic=EMPTY, sensor={"noise_sigma": 0.0})


def _car_ahead(scene: SceneSpec, distance: float, heading: float = 0.0, behind: bool = False) -> Track:
    body = make_vehicle(np.random.default_rng(5), "car", 70.0)
    f0, f1, *_ = body.shape.bounds
    half = (f1 - f0) / 2
    foot = -scene.camera.corner_offset_m
    sign = -1.0 if behind else 1.0
    return Track(1, body, None, 0, np.array([foot]), np.array([foot + sign * (distance + half)]),
                 np.array([heading]))


_RUNS: dict[float, SceneRun] = {}


def _run(scene: SceneSpec, tracks: list[Track]) -> SceneRun:
    """One scene instance per lighting (the static background is traced once), with ``tracks`` placed."""
    sun = scene.lighting.sun
    if sun not in _RUNS:
        _RUNS[sun] = SceneRun(scene, seed=0, tracks=[])
    run = _RUNS[sun]
    run.tracks = list(tracks)
    return run


def _render(scene: SceneSpec, track: Track):
    run = _run(scene, [track])
    _, rendered, objects = next(run.frames())
    return run, rendered, objects


@pytest.mark.parametrize("distance", [5.0, 10.0, 15.0, 20.0, 25.0, 30.0])
def test_bottom_edge_on_the_predicted_row(distance: float) -> None:
    scene = _scene()
    track = _car_ahead(scene, distance)
    run, rendered, objects = _render(scene, track)
    assert len(objects) == 1
    obj = objects[0]
    assert obj.cls == "vehicle" and obj.subclass == "car" and obj.track_id == 1
    assert obj.distance_m == pytest.approx(distance, abs=1e-3)
    predicted = GroundGeometry(scene.camera.height_m, ERP).row_of_distance(distance)
    bottom = obj.box.y + obj.box.h - 0.5  # pixel-centre row of the box's bottom edge (camera.ground)
    assert abs(bottom - predicted) <= 1.0, (bottom, predicted)
    assert GroundGeometry(scene.camera.height_m, ERP).box_distance(obj.box) == pytest.approx(distance, rel=0.08)
    # the car is centred on longitude 0 (straight ahead = ERP column W/2)
    assert obj.box.centre[0] == pytest.approx(ERP[0] / 2, abs=1.5)
    assert obj.visibility == 1.0 and obj.full_box == obj.box
    f0, f1, *_ = track.body.shape.bounds
    assert obj.ground_xy == pytest.approx((0.0, distance + (f1 - f0) / 2), abs=1e-3)


def test_box_is_the_bounding_box_of_the_id_buffer_pixels() -> None:
    scene = _scene()
    _, rendered, objects = _render(scene, _car_ahead(scene, 12.0, heading=0.6))
    ids = rendered.ids.reshape(ERP[1], ERP[0])
    rows, cols = np.nonzero(ids == 1)
    box = objects[0].box
    assert (box.x, box.y, box.w, box.h) == (cols.min(), rows.min(), cols.max() - cols.min() + 1,
                                            rows.max() - rows.min() + 1)
    assert rows.size > 500


def test_box_behind_the_camera_wraps_across_the_seam() -> None:
    scene = _scene()
    _, rendered, objects = _render(scene, _car_ahead(scene, 6.0, behind=True))
    box = objects[0].box
    assert 0 <= box.x < ERP[0] and box.x + box.w > ERP[0]
    assert box.centre[0] == pytest.approx(ERP[0], abs=1.5)  # longitude 180 degrees is the seam
    ids = rendered.ids.reshape(ERP[1], ERP[0])
    cols = np.nonzero((ids == 1).any(axis=0))[0]
    assert set(cols) == {c % ERP[0] for c in range(int(box.x), int(box.x + box.w))}


def test_cast_shadow_pixels_are_labelled_50_not_255() -> None:
    scene = _scene(sun=1.0)
    run, rendered, objects = _render(scene, _car_ahead(scene, 8.0, heading=1.2))
    labels = label_image(rendered, run.renderer.roi, ERP).reshape(-1)
    shadow = labels == LABEL_SHADOW
    assert shadow.sum() > 300
    assert not np.any(rendered.ids[shadow] > 0)
    assert np.all(labels[rendered.ids > 0] == LABEL_OBJECT)
    assert np.all(labels[~run.renderer.roi] == LABEL_OUTSIDE_ROI)
    # the shadow falls away from the sun: its ground points lie on the far side of the car
    bg = run.renderer._layers(0.0)[4]
    xz = bg.hit_xz[shadow]
    away = -run.renderer.light.sun_dir[[0, 2]]
    track = run.tracks[0]
    rel = xz - np.array((track.x[0], track.z[0]))
    assert float(np.median(rel @ away)) > 0.5
    # and it is darker in the rendered frame than the sunlit ground around it
    from omnibench.camera.dualfisheye import ErpConverter

    erp = ErpConverter(run.calib, ERP).convert(rendered.image).mean(axis=2).reshape(-1)
    ground = (bg.kind == 1) & ~shadow & (rendered.ids == 0) & run.renderer.roi
    near = ground & (np.hypot(bg.hit_xz[:, 0] - track.x[0], bg.hit_xz[:, 1] - track.z[0]) < 6.0)
    inner = shadow & (np.hypot(bg.hit_xz[:, 0] - track.x[0], bg.hit_xz[:, 1] - track.z[0]) < 6.0)
    assert erp[inner].mean() < 0.75 * erp[near].mean()


def test_no_shadow_label_without_sun() -> None:
    scene = _scene(sun=0.0)
    run, rendered, _ = _render(scene, _car_ahead(scene, 8.0))
    labels = label_image(rendered, run.renderer.roi, ERP)
    assert not np.any(labels == LABEL_SHADOW)


def test_seam_box_largest_gap() -> None:
    width = 100
    pixels = np.array([2 * width + 98, 3 * width + 99, 3 * width + 0, 4 * width + 3])
    box = seam_box(pixels, width)
    assert (box.x, box.y, box.w, box.h) == (98.0, 2.0, 6.0, 3.0)
    plain = seam_box(np.array([10, 15, width + 12]), width)
    assert (plain.x, plain.y, plain.w, plain.h) == (10.0, 0.0, 6.0, 2.0)


def test_visibility_drops_when_occluded() -> None:
    scene = _scene()
    near = _car_ahead(scene, 6.0)
    far_body = make_vehicle(np.random.default_rng(9), "bus", 70.0)
    f0, f1, *_ = far_body.shape.bounds
    foot = -scene.camera.corner_offset_m
    far = Track(2, far_body, None, 0, np.array([foot]), np.array([foot + 14.0 + (f1 - f0) / 2]), np.array([0.0]))
    _, rendered, objects = next(_run(scene, [near, far]).frames())
    by_id = {o.track_id: o for o in objects}
    assert by_id[1].visibility == 1.0
    assert 0.0 < by_id[2].visibility < 1.0
    assert by_id[2].full_box.h > by_id[2].box.h
    assert math.isclose(by_id[2].distance_m, 14.0, abs_tol=1e-3)


def test_swaying_camera_moves_the_ground_truth_with_the_image() -> None:
    """wind: the box of a parked car follows the camera's pitch, and the background sways with it."""
    base = _scene()
    scene = base.model_copy(update={"camera": base.camera.model_copy(update={"sway_deg": 1.0, "sway_hz": 0.25}),
                                    "seconds": 2.0, "erp_size": (640, 320), "frame_size": (640, 320)})
    track = _car_ahead(scene, 10.0)
    frames = 20
    track = Track(1, track.body, None, 0, np.repeat(track.x, frames), np.repeat(track.z, frames),
                  np.repeat(track.heading, frames))
    run = SceneRun(scene, seed=0, tracks=[track])
    rows, images = [], []
    for _, rendered, objects in run.frames():
        rows.append(objects[0].box.y + objects[0].box.h)
        images.append(rendered.image.astype(int))
        ids = rendered.ids.reshape(320, 640)
        r, c = np.nonzero(ids == 1)
        assert (objects[0].box.y, objects[0].box.h) == (r.min(), r.max() - r.min() + 1)
    assert max(rows) - min(rows) >= 2  # 1 degree of pitch is ~1.8 px at H = 320
    assert np.abs(images[0] - images[5]).mean() > 1.0


def test_ground_velocity_of_a_car_driving_at_known_speed() -> None:
    """A car driving straight away from the camera at 8 m/s: GT velocity (8, 0) rotated into the foot axes."""
    scene = _scene()
    start = _car_ahead(scene, 10.0)
    frames = 5
    step = 8.0 / scene.fps
    z = start.z[0] + step * np.arange(frames)
    track = Track(1, start.body, None, 0, np.full(frames, start.x[0]), z, np.zeros(frames))
    run = _run(scene.with_overrides(seconds=frames / scene.fps), [track])
    run.num_frames = frames
    objects = [objs for _, _, objs in run.frames()]
    for k, objs in enumerate(objects):
        (car,) = objs
        vx, vz = car.ground_velocity
        assert math.hypot(vx, vz) == pytest.approx(8.0, abs=1e-3)
        if 0 < k < frames - 1:  # the velocity points along the motion in the ground coordinates of ground_xy
            before, after = objects[k - 1][0].ground_xy, objects[k + 1][0].ground_xy
            expected = ((after[0] - before[0]) * scene.fps / 2, (after[1] - before[1]) * scene.fps / 2)
            assert (vx, vz) == pytest.approx(expected, abs=2e-3)
