"""The synthetic downward-fisheye rig (``docs/fisheye.md``).

Actors placed by hand under a fisheye lens 8 m up (the rig's default) and a rendered sunny
preset: the renderer's exact ground distances against the camera model
(:class:`omnibench.camera.fisheye.FisheyeCamera`) the clip carries, the clip's camera block,
and the scene/CLI plumbing that must leave the THETA scenes as they were.
"""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from omnibench.camera.fisheye import FisheyeCamera
from omnibench.cli.generate import with_rig
from omnibench.clips.camera import geometry_for
from omnibench.clips.formats.native import read_native
from omnibench.clips.synth.actors import make_pedestrian, make_vehicle, make_wheeled
from omnibench.clips.synth.generate import SceneRun, generate_clip, resolve_scene
from omnibench.clips.synth.presets import preset, scene_for
from omnibench.clips.synth.spec import SceneSpec
from omnibench.clips.synth.traffic import Track
from omnibench.errors import OmnibenchError

EMPTY = {"vehicles_per_min": 0, "pedestrians_per_min": 0, "cyclists_per_min": 0, "wheelchairs_per_min": 0}
DISTANCES = (3.0, 8.0, 15.0, 20.0, 25.0)


def _empty_scene(**rig) -> SceneSpec:
    """No traffic, no sun; the pole over the west sidewalk with image "up" towards north (yaw 0)."""
    return SceneSpec(name="test", seconds=0.1, fps=10, camera={"yaw_deg": 0.0, "corner_offset_m": 8.75},
                     lighting={"sun": 0.0, "ambient": 0.6}, traffic=EMPTY, sensor={"noise_sigma": 0.0},
                     rig=rig)


_RUNS: dict[tuple, SceneRun] = {}
_IDS = itertools.count(1)  # a renderer keeps each track id's solids: every placed body gets its own id


def _objects(scene: SceneSpec, tracks: list[Track]):
    key = tuple(sorted(scene.rig.model_dump().items()))
    if key not in _RUNS:
        _RUNS[key] = SceneRun(scene, seed=0, tracks=[])
    run = _RUNS[key]
    run.tracks = list(tracks)
    _, _, objects = next(run.frames(truth_only=True))
    return run, objects


def _placed(body, foot: np.ndarray, distance: float, azimuth_deg: float, radial: bool) -> Track:
    """``body`` with its nearest ground contact ``distance`` from the foot, straight out along ``azimuth_deg``.

    ``radial`` heads it away from the camera (end-on), else across the line of sight (side-on).
    """
    f0, f1, r0, r1, _ = body.shape.bounds
    half = (f1 - f0) / 2 if radial else (r1 - r0) / 2
    a = math.radians(azimuth_deg)
    c = distance + half
    heading = a if radial else a + math.pi / 2
    return Track(next(_IDS), body, None, 0, np.array([foot[0] + c * math.sin(a)]), np.array([foot[1] + c * math.cos(a)]),
                 np.array([heading]))


@pytest.mark.parametrize("azimuth", [0.0, 90.0, 180.0, 270.0])
@pytest.mark.parametrize("kind", ["car_end_on", "car_side_on", "pedestrian", "wheelchair"])
def test_box_contact_distance_agrees_with_the_renderer_within_2_percent(kind: str, azimuth: float) -> None:
    """The camera model's distance of the annotated box's contact point, within 2 % inside 25 m.

    Objects stand on the image axes through the nadir, where the contact rule's radial line
    meets the footprint's nearest point (docs/fisheye.md: off the axes an axis-aligned box
    loses the object's width and its distance comes out short).
    """
    scene = _empty_scene()
    rng = np.random.default_rng(5)
    body = {"car_end_on": make_vehicle(rng, "car", 70.0), "car_side_on": make_vehicle(rng, "car", 70.0),
            "pedestrian": make_pedestrian(rng), "wheelchair": make_wheeled(rng, "wheelchair")}[kind]
    foot = _objects(scene, [])[0].rig.foot
    for d in DISTANCES:
        run, objects = _objects(scene, [_placed(body, foot, d, azimuth, radial=kind != "car_side_on")])
        assert len(objects) == 1, (kind, azimuth, d)
        obj = objects[0]
        assert obj.distance_m == pytest.approx(d, abs=1e-3)
        assert obj.visibility > 0.99
        assert run.lens.box_distance(obj.box) == pytest.approx(d, rel=0.02), (kind, azimuth, d, obj.box)


def test_box_lies_on_the_side_of_the_image_its_azimuth_says() -> None:
    """Image up = the pole's heading (north here), right = east: a map seen from above."""
    scene = _empty_scene()
    run, _ = _objects(scene, [])
    body = make_pedestrian(np.random.default_rng(1))
    centre = np.array(run.lens.frame_size) / 2
    for azimuth, direction in ((0.0, (0, -1)), (90.0, (1, 0)), (180.0, (0, 1)), (270.0, (-1, 0))):
        _, objects = _objects(scene, [_placed(body, run.rig.foot, 10.0, azimuth, radial=True)])
        offset = np.array(objects[0].box.centre) - centre
        assert np.dot(offset, direction) > 0.9 * np.linalg.norm(offset), (azimuth, offset)


@pytest.fixture(scope="module")
def sunny_fisheye_truth():
    """Ground truth of 20 s of the sunny preset under the default fisheye rig, and its lens."""
    scene = resolve_scene(scene_for("sunny").with_overrides(rig="fisheye"), 20.0, 5.0, None)
    run = SceneRun(scene, seed=1)
    return run.lens, [o for _, _, objs in run.frames(truth_only=True) for o in objs]


def test_rendered_preset_ground_points_image_inside_their_objects(sunny_fisheye_truth) -> None:
    """Every object's exact ground position, imaged by the clip's camera model, falls inside its full box.

    Holds at every azimuth (unlike the box contact rule), so it checks the renderer's rays
    against the camera model everywhere in the image circle.
    """
    lens, objects = sunny_fisheye_truth
    near = [o for o in objects if o.distance_m < 25.0]
    assert len(near) > 100
    for o in near:
        u, v = lens.ground_to_pixel(*o.ground_xy)
        b = o.full_box
        assert b.x - 1 <= u + 0.5 <= b.x + b.w + 1 and b.y - 1 <= v + 0.5 <= b.y + b.h + 1, (o, u, v)
        assert math.hypot(*o.ground_xy) >= o.distance_m - 1e-3


def test_rendered_preset_box_distances_are_short_off_axis_never_long(sunny_fisheye_truth) -> None:
    """The contact rule on the rendered preset: at most 2.5 % long, biased short off the axes.

    The bias is one-sided (an axis-aligned box reaches nearer the nadir than the object,
    docs/fisheye.md); what comes out long is pixel quantisation and thin ground contacts
    (bicycle wheels). The median object is within 2 %.
    """
    lens, objects = sunny_fisheye_truth
    whole = [o for o in objects if 1.0 < o.distance_m < 25.0 and o.visibility == 1.0]
    assert len(whole) > 100
    rel = np.array([(lens.box_distance(o.box) - o.distance_m) / o.distance_m for o in whole])
    assert rel.max() <= 0.025
    assert np.median(np.abs(rel)) <= 0.02
    assert np.percentile(rel, 5) < -0.02  # the off-axis bias is there (it is not a tolerance that hides it)


def test_fisheye_clip_carries_its_calibration(tmp_path) -> None:
    """The written clip is a perspective clip whose camera block gives back the renderer's lens."""
    scene = scene_for("sunny").with_overrides(rig={"height_m": 10.0, "tilt_deg": 20.0, "fov_deg": 190.0})
    path = generate_clip(scene, tmp_path / "clip", seed=1, seconds=1.0, fps=4.0, size=(192, 160))
    clip = read_native(path)
    info = clip.info
    assert info.projection == "perspective" and not info.periodic
    assert info.frame_size == (192, 160) and info.ref_size == (192, 160)
    assert info.camera["synthetic"]["rig"] == "fisheye"
    geometry = geometry_for(info, info.ref_size)
    assert isinstance(geometry, FisheyeCamera)
    assert geometry.height_m == 10.0 and geometry.tilt_deg == 20.0 and geometry.theta_max_deg == 95.0
    assert (geometry.cx, geometry.cy, geometry.radius_px) == (95.5, 79.5, 80.0)
    assert clip.roi is not None and clip.roi.shape == (160, 192)
    assert clip.roi[0, 0] == 0 and clip.roi[0, -1] == 0  # outside the image circle


def test_theta_scenes_keep_their_mapping() -> None:
    """The THETA rig leaves ``rig`` out of the scene mapping hashed into clip keys."""
    sunny = preset("sunny")
    assert sunny.rig is None and "rig" not in sunny.to_mapping()
    assert sunny.with_overrides(rig="dual_fisheye").to_mapping() == sunny.to_mapping()
    fisheye = sunny.with_overrides(rig="fisheye")
    assert fisheye.to_mapping()["rig"]["height_m"] == 8.0
    assert fisheye.to_mapping() != sunny.to_mapping()


def test_scene_file_rig_block(tmp_path) -> None:
    path = tmp_path / "f.yaml"
    path.write_text("base: sunny\nrig:\n  kind: fisheye\n  height_m: 12\n  model: equisolid\n")
    scene = scene_for(str(path))
    assert scene.rig.height_m == 12.0 and scene.rig.model == "equisolid"
    path.write_text("base: sunny\nrig:\n  height_m: 40\n")
    with pytest.raises(OmnibenchError) as err:
        scene_for(str(path))
    assert err.value.where.endswith("rig.height_m")
    path.write_text("base: sunny\nrig:\n  model: orthographic\n  fov_deg: 200\n")
    with pytest.raises(OmnibenchError, match="orthographic"):
        scene_for(str(path))


def test_cli_rig_options() -> None:
    sunny = preset("sunny")
    assert with_rig(sunny, None, None, None, None, None) is sunny
    scene = with_rig(sunny, "fisheye", 6.0, 30.0, "stereographic", 170.0)
    assert (scene.rig.height_m, scene.rig.tilt_deg, scene.rig.model, scene.rig.fov_deg) == (6.0, 30.0,
                                                                                            "stereographic", 170.0)
    assert with_rig(scene, "dual_fisheye", None, None, None, None).to_mapping() == sunny.to_mapping()
    with pytest.raises(OmnibenchError) as err:
        with_rig(sunny, None, 6.0, None, None, None)
    assert err.value.where == "--height"
    with pytest.raises(OmnibenchError) as err:
        with_rig(sunny, "fisheye", None, 120.0, None, None)
    assert err.value.where == "--tilt"
    with pytest.raises(OmnibenchError) as err:
        with_rig(sunny, "pinhole", None, None, None, None)
    assert err.value.where == "--rig"


def test_cli_generate_fisheye(tmp_path, capsys) -> None:
    """``omnibench generate sunny --rig fisheye``: square fisheye frames; a lens option alone is one error line."""
    from typer.testing import CliRunner

    from omnibench.cli import app, main
    from omnibench.clips.sources import PackedSource

    out = tmp_path / "f"
    result = CliRunner().invoke(app, ["generate", "sunny", "--rig", "fisheye", "--height", "10", "--out", str(out),
                                      "--seconds", "0.4", "--fps", "5", "--size", "160x160"])
    assert result.exit_code == 0, result.output
    info = read_native(out / "clip.omnibench.json").info
    assert info.frame_size == (160, 160) and info.camera["height_m"] == 10.0
    assert PackedSource(out / "frames.obf").frame(0).shape == (160, 160, 3)
    capsys.readouterr()
    with pytest.raises(SystemExit) as code:
        main(["generate", "sunny", "--tilt", "10", "--out", str(tmp_path / "g")])
    assert code.value.code == 2
    assert capsys.readouterr().err.strip() == "error: --tilt: applies to the fisheye rig only (add --rig fisheye)"
    assert not (tmp_path / "g").exists()


def test_clip_key_tells_the_rigs_apart(tmp_path) -> None:
    """A config's clip of the fisheye scene file gets another cache key than the same preset on the THETA."""
    from omnibench.config import load_config
    from omnibench.runner.plan import clip_refs

    (tmp_path / "f.yaml").write_text("base: sunny\nrig: fisheye\n")
    (tmp_path / "c.yaml").write_text("name: t\nclips:\n  - synthetic: sunny\n    seed: 1\n"
                                     "  - synthetic: f.yaml\n    seed: 1\ndetectors:\n  - name: mog2\n")
    refs = clip_refs(load_config(tmp_path / "c.yaml"))
    assert len({r.key for r in refs}) == 2


def test_front_end_reads_fisheye_frames_as_they_are(tmp_path) -> None:
    """The detectors' front end takes a fisheye clip as a plain (non-periodic) image: at its frame size, or
    resized to ``processing_width`` (aspect kept) when one is given, as for any perspective clip."""
    from omnibench.clips.loader import open_clip
    from omnibench.detectors.frontend import FrontEnd

    path = generate_clip(scene_for("sunny").with_overrides(rig="fisheye"), tmp_path / "clip", seed=1,
                         seconds=0.2, fps=5.0, size=(128, 128))
    clip = open_clip(path)
    frame = next(iter(clip.open_frames()))
    for width, expected in ((None, (128, 128)), (64, (64, 64))):
        front = FrontEnd(processing_width=width)
        front.reset(clip.info)
        assert front.image_size == expected and not front.periodic
        image, _ = front.prepare(frame, 0)
        assert image.shape == (*expected[::-1], 3)


def test_contact_sheet_with_a_fisheye_scene(tmp_path) -> None:
    """A fisheye-rig scene gets a row of the contact sheet as wide as a THETA row."""
    import cv2

    from omnibench.clips.synth.sheet import contact_sheet

    (tmp_path / "f.yaml").write_text("base: sunny\nrig: fisheye\n")
    path = contact_sheet(tmp_path / "s.png", ["sunny", str(tmp_path / "f.yaml")], seconds=0.2, frames=1,
                         size=(128, 64))
    sheet = cv2.imread(str(path))
    assert sheet.shape == (128, 256, 3)
    fisheye_row = sheet[64:]
    assert fisheye_row[30:, :30].max() == 0 and fisheye_row[20:44, 40:88].mean() > 20  # centred, black beside (below the caption)


@pytest.mark.parametrize("azimuth", [0.0, 90.0, 270.0])
def test_tilted_lens_box_distances_forward_and_sideways(azimuth: float) -> None:
    """A lens tilted 40° towards the pole's heading: the contact rule still gives the renderer's distances.

    Pedestrians (thin, so their boxes lose little to their width) straight ahead and to the
    sides, within 2 % inside 25 m: the nadir pixel and the tilted ground geometry of the clip's
    camera model match the renderer's.
    """
    scene = _empty_scene(tilt_deg=40.0)
    foot = _objects(scene, [])[0].rig.foot
    body = make_pedestrian(np.random.default_rng(2))
    for d in DISTANCES:
        run, objects = _objects(scene, [_placed(body, foot, d, azimuth, radial=True)])
        assert len(objects) == 1
        assert run.lens.box_distance(objects[0].box) == pytest.approx(d, rel=0.02), (azimuth, d, objects[0].box)


def test_run_fills_detection_rate_by_distance(tmp_path, monkeypatch) -> None:
    """End to end: a fisheye-rig clip through the runner gets detection rates per distance bin.

    Every bin the ground truth reaches has a cell whose counts are the ground truth's, and
    bins it does not reach have none (empty, not a zero rate).
    """
    from omnibench import api
    from omnibench.clips.synth.generate import scene_ground_truth
    from omnibench.evaluation.detection_rate import assign_bins

    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    (tmp_path / "f.yaml").write_text("base: sunny\nrig: fisheye\n")
    config = {"name": "fish", "clips": [{"synthetic": str(tmp_path / "f.yaml"), "seed": 1, "seconds": 5,
                                         "size": "192x192"}],
              "detectors": [{"name": "mog2"}], "evaluation": {"bootstrap": 0, "warmup_frames": 10},
              "report": {"formats": ["md"]}}
    outcome = api.run(config, run_dir=str(tmp_path / "run"))
    metrics = json.loads((Path(outcome.run_dir) / "metrics.json").read_text())
    rates = metrics["methods"]["mog2"]["detection_rate"]["all"]
    truth = scene_ground_truth(scene_for(str(tmp_path / "f.yaml")), 1, seconds=5.0, size=(192, 192))
    kept = [o for k, objs in truth.items() if k >= 10 for o in objs if not o.ignore]
    edges = [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0]
    expected = {b: int(n) for b, n in zip(*np.unique(assign_bins(np.array([o.distance_m for o in kept]), edges),
                                                     return_counts=True), strict=True)}
    got = {b: cell["frame"]["total"] for b, cell in rates.items() if b != "all"}
    assert got == expected
    assert sum(1 for b in got if "-" in b) >= 5  # the distance bins inside 35 m are filled
