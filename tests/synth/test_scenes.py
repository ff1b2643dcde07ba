"""Scene specs, presets and scene files."""

from __future__ import annotations

from pathlib import Path

import pytest

from omnibench.clips.synth.generate import resolve_scene
from omnibench.clips.synth.presets import PRESETS, describe, scene_for
from omnibench.clips.synth.spec import SceneSpec
from omnibench.errors import OmnibenchError


def test_every_preset_validates_and_is_described() -> None:
    summaries = describe()
    assert set(summaries) == set(PRESETS) >= {"sunny", "cloudy", "dusk", "rain", "wind", "busy", "paper"}
    for name in PRESETS:
        scene = scene_for(name)
        assert scene.name == name and summaries[name]
    assert scene_for("paper").seconds == 110 * 60
    assert scene_for("sunny").lighting.sun > 0 and scene_for("cloudy").lighting.sun == 0
    assert scene_for("wind").camera.sway_deg > 0


def test_defaults_match_the_issue() -> None:
    scene = SceneSpec()
    assert (scene.seconds, scene.fps, scene.frame_size, scene.erp_size) == (60.0, 10.0, (1280, 640), (1280, 640))
    assert scene.camera.height_m == 3.0 and scene.layout.lane_width_m == 3.5
    assert scene.layout.lanes_per_direction * 2 == 4 and scene.traffic.max_vehicle_kmh <= 70


def test_scene_file_with_base_preset(tmp_path: Path) -> None:
    path = tmp_path / "corner.yaml"
    path.write_text("base: sunny\ncamera:\n  height_m: 4.5\ntraffic:\n  busy_hours: 3\n", encoding="utf-8")
    with pytest.raises(OmnibenchError, match=r"traffic\.busy_hours"):
        scene_for(str(path))
    path.write_text("base: sunny\ncamera:\n  height_m: 4.5\n", encoding="utf-8")
    scene = scene_for(str(path))
    assert scene.camera.height_m == 4.5 and scene.lighting == scene_for("sunny").lighting
    assert scene.name == "corner"


def test_bad_input_is_one_clear_error(tmp_path: Path) -> None:
    with pytest.raises(OmnibenchError, match="unknown scene preset|neither a scene preset"):
        scene_for("foggy")
    bad = tmp_path / "bad.yaml"
    bad.write_text("camera: [1, 2\n", encoding="utf-8")
    with pytest.raises(OmnibenchError, match=r"bad\.yaml:\d+"):
        scene_for(str(bad))
    with pytest.raises(OmnibenchError, match="2:1"):
        resolve_scene(scene_for("sunny"), None, None, (640, 480))
    with pytest.raises(OmnibenchError, match="camera.height_m"):
        resolve_scene({"camera": {"height_m": -1}}, None, None, None)


def test_cli_generate_with_summary(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from omnibench.cli import app

    result = CliRunner().invoke(app, ["generate", "cloudy", "--out", str(tmp_path / "c"), "--seed", "2",
                                      "--seconds", "0.4", "--fps", "5", "--size", "128x64", "--summary"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "c" / "clip.omnibench.json").is_file()
    assert len(list((tmp_path / "c" / "labels").iterdir())) == 2
    header = next(line for line in result.output.splitlines() if line.startswith("class"))
    assert "0-5" in header and "30-35" in header and ">=35" in header
    assert any(line.startswith("pedestrian") for line in result.output.splitlines())
    assert any(line.startswith("objects: ") and "per minute of clip" in line and "boxes per frame" in line
               for line in result.output.splitlines())
    assert any(line.startswith("lighting events: 0 of 2 frames") for line in result.output.splitlines())


def test_density_counts_groups_once_and_objects_entering() -> None:
    from omnibench.camera.seam import Box
    from omnibench.clips.model import GroundTruthObject
    from omnibench.clips.synth.summary import density

    def ped(track: int, group: int | None = None, ignore: bool = False) -> GroundTruthObject:
        return GroundTruthObject(track, "pedestrian", Box(0.0, 0.0, 2.0, 4.0), group_id=group, ignore=ignore)

    # 30 s at 10 fps: a pair walking together from frame 0, one walker entering at frame 100, one far (ignored)
    gt = {0: (ped(1, 7), ped(2, 7), ped(9, ignore=True)), 100: (ped(1, 7), ped(3)), 299: (ped(3),)}
    d = density(gt, num_frames=300, fps=10.0)
    assert d["objects"] == 3 and d["objects_per_min"] == 6.0
    assert d["units_per_min"] == 4.0  # the pair counts once
    assert d["entering_per_min"] == 2.0  # track 3 only
    assert d["boxes_per_frame"] == 5 / 300
