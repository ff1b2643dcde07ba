"""The shaky preset: sunny's scene and traffic on a vibrating mount, seeded and deterministic."""

from __future__ import annotations

import math

import numpy as np

from omnibench.clips.synth.generate import SceneRun, generate_clip, resolve_scene
from omnibench.clips.synth.presets import scene_for
from omnibench.clips.synth.rig import CameraRig


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return math.degrees(math.acos(min(1.0, (np.trace(a.T @ b) - 1) / 2)))


def test_shaky_is_sunny_with_a_stronger_sway_and_the_same_traffic() -> None:
    shaky, sunny, wind = scene_for("shaky"), scene_for("sunny"), scene_for("wind")
    assert shaky.camera.sway_deg > 5 * wind.camera.sway_deg and shaky.camera.sway_hz > wind.camera.sway_hz
    same = shaky.model_dump()
    same["camera"], same["name"], same["description"] = (sunny.model_dump()["camera"], sunny.name,
                                                          sunny.description)
    assert same == sunny.model_dump()

    def first_actors(name: str) -> list[tuple[str, float]]:
        run = SceneRun(resolve_scene(scene_for(name), 2.0, None, (128, 64)), seed=4)
        return [(t.body.subclass, round(float(t.x[0]), 3)) for t in run.tracks[:10]]

    assert first_actors("shaky") == first_actors("sunny")
    # how far the camera turns within 0.2 s: several times the wind preset's sway
    turn = {name: max(_angle(CameraRig(scene_for(name).camera).rotation(t), CameraRig(scene_for(name).camera)
                                                                              .rotation(t + 0.2))
                      for t in np.arange(0, 3, 0.1)) for name in ("wind", "shaky")}
    assert turn["shaky"] > 5 * turn["wind"] > 0


def test_shaky_frames_are_deterministic(tmp_path) -> None:
    from omnibench.clips.formats.native import read_native

    scene = resolve_scene(scene_for("shaky"), 1.0, 10.0, (256, 128))
    a = list(read_native(generate_clip(scene, tmp_path / "a", seed=5)).frames())
    b = list(read_native(generate_clip(scene, tmp_path / "b", seed=5)).frames())
    assert len(a) == 10 and all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not np.array_equal(a[0], a[5])
