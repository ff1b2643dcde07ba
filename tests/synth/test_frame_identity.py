"""The frames read from the packed store are, byte for byte, the frames the renderer made before the store existed.

The reference is rendered directly, with the sensor step as it was when frames were
stored raw (copied below): exposure and drift gain, 8-bit saturation, one signed noise bank
per clip drawn from the noise seed, a window of it added per frame with ``cv2.add``, then
RGB to BGR. Every sensor feature is covered: noise, vignetting, rain, a swaying camera,
cloud shadows, the fisheye rig, a noise-free sensor, and the lossy store (untouched).
See docs/frames.md.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from omnibench.clips.formats.native import read_native
from omnibench.clips.packed.noise import SensorFrame
from omnibench.clips.synth import render
from omnibench.clips.synth.generate import SceneRun, generate_clip, resolve_scene
from omnibench.clips.synth.presets import scene_for
from omnibench.clips.synth.sensor import NOISE_PAD
from omnibench.clips.synth.spec import SceneSpec
from tests.clips.clips_factory import outside_allowed

SMALL = {"seconds": 2.5, "fps": 10.0, "size": (256, 128)}


def _reference_sensor(self, rgb: np.ndarray, frame_index: int, t: float) -> SensorFrame:
    """The renderer's sensor step as it was with the raw store (kept verbatim but for the bank cache)."""
    h, w = self.df.shape
    sensor = self.scene.sensor
    img = rgb.reshape(h, w, 3)
    if self.scene.weather.rain > 0:
        self._rain(img, frame_index)
    gain = 255.0 * sensor.exposure * self.drift(t)
    out = cv2.convertScaleAbs(img, alpha=gain)
    if sensor.noise_sigma > 0:
        if not hasattr(self, "_reference_bank"):
            rng = np.random.default_rng(self.noise_seed)
            bank = rng.normal(0.0, sensor.noise_sigma, (h + NOISE_PAD, w + NOISE_PAD, 3))
            self._reference_bank = np.round(bank).astype(np.int16)
        rng = np.random.default_rng((self.noise_seed, frame_index))
        dy, dx = int(rng.integers(NOISE_PAD)), int(rng.integers(NOISE_PAD))
        noise = self._reference_bank[dy:dy + h, dx:dx + w]
        out = cv2.add(out, noise, dtype=cv2.CV_8U)
    return SensorFrame(cv2.cvtColor(out, cv2.COLOR_RGB2BGR))


def _reference_frames(scene: SceneSpec, seed: int, monkeypatch: pytest.MonkeyPatch) -> list[np.ndarray]:
    with monkeypatch.context() as m:
        m.setattr(render.FrameRenderer, "_sensor", _reference_sensor)
        rendered = [r for _, r, _ in SceneRun(scene, seed).frames()]
    assert all(r.sensor.bank is None for r in rendered)  # the reference step ran, not the current one
    return [r.image for r in rendered]


def _scene(name: str) -> SceneSpec:
    if name == "fisheye":
        return scene_for("dusk").with_overrides(rig={})
    if name == "noise_free":
        base = scene_for("dusk")
        return base.with_overrides(sensor={**base.sensor.model_dump(), "noise_sigma": 0.0})
    return scene_for(name)


CASES = {  # what each case exercises at the sensor
    "sunny": "noise sigma 2, vignetting 0.25, hard shadows",
    "cloudy": "noise, illumination drift",
    "rain": "rain streaks, noise sigma 2.5",
    "dusk": "vignetting 0.35, noise sigma 3, dark frames",
    "wind": "a swaying camera (every pixel changes between frames)",
    "sunny_clouds": "cloud-shadow transits",
    "paper": "the paper preset's sensor",
    "fisheye": "one downward fisheye lens",
    "noise_free": "noise sigma 0",
}


@pytest.mark.parametrize("name", list(CASES))
def test_packed_and_raw_stores_hold_the_reference_frames(tmp_path: Path, monkeypatch, name: str) -> None:
    scene = resolve_scene(_scene(name), **SMALL)
    reference = _reference_frames(scene, 3, monkeypatch)
    packed = generate_clip(scene, tmp_path / "packed", seed=3)
    raw = generate_clip(scene, tmp_path / "raw", seed=3, raw_frames=True)
    assert (packed.parent / "frames.obf").is_file() and not (packed.parent / "frames.npy").exists()
    assert (raw.parent / "frames.npy").is_file()
    assert packed.read_text().replace("frames.obf", "frames.npy") == raw.read_text()
    for store in (packed, raw):
        frames = list(read_native(store).frames())
        assert len(frames) == len(reference) == 25
        assert all(np.array_equal(a, b) for a, b in zip(frames, reference, strict=True)), store
    source = read_native(packed).open_frames
    for i in (24, 0, 13, 29 % 25):  # one by one, in any order
        assert np.array_equal(source.frame(i), reference[i])


def test_full_size_frames_are_the_reference_frames(tmp_path: Path, monkeypatch) -> None:
    for name in ("sunny", "rain"):
        scene = resolve_scene(scene_for(name), 0.4, 10.0, (1280, 640))
        reference = _reference_frames(scene, 2, monkeypatch)
        frames = list(read_native(generate_clip(scene, tmp_path / name, seed=2)).frames())
        assert len(frames) == 4 and frames[0].shape == (640, 1280, 3)
        assert all(np.array_equal(a, b) for a, b in zip(frames, reference, strict=True)), name


def test_the_lossy_store_is_untouched(tmp_path: Path, monkeypatch) -> None:
    base = scene_for("dusk")
    scene = resolve_scene(base.with_overrides(sensor={**base.sensor.model_dump(), "lossy": True}), 1.0, 10.0,
                          (256, 128))
    reference = _reference_frames(scene, 3, monkeypatch)
    video = cv2.VideoWriter(str(tmp_path / "reference.mp4"), cv2.VideoWriter_fourcc(*"mp4v"), 10.0, (256, 128))
    for frame in reference:
        video.write(frame)
    video.release()
    clip = generate_clip(scene, tmp_path / "lossy", seed=3)
    assert sorted(p.name for p in clip.parent.glob("frames.*")) == ["frames.mp4"]
    assert (clip.parent / "frames.mp4").read_bytes() == (tmp_path / "reference.mp4").read_bytes()


_GENERATE = """
import sys
from omnibench.clips.synth.generate import generate_clip
from omnibench.clips.synth.presets import scene_for
generate_clip(scene_for("rain"), sys.argv[1], seed=6, seconds=1.5, fps=10, size=(256, 128))
"""


def test_the_same_seed_gives_the_same_store_in_any_process(tmp_path: Path) -> None:
    runs = [subprocess.Popen([sys.executable, "-c", _GENERATE, str(tmp_path / f"p{k}")]) for k in range(2)]
    assert [p.wait() for p in runs] == [0, 0]  # two processes at once
    generate_clip(scene_for("rain"), tmp_path / "here", seed=6, seconds=1.5, fps=10, size=(256, 128))
    stores = [(tmp_path / d / "frames.obf").read_bytes() for d in ("p0", "p1", "here")]
    assert stores[0] == stores[1] == stores[2]


def test_clips_convert_points_a_native_annotation_at_the_store(tmp_path: Path) -> None:
    from omnibench.clips.convert import convert_clip

    clip = read_native(generate_clip(scene_for("sunny"), tmp_path / "clip", seed=2, seconds=1.0, fps=10,
                                     size=(128, 64)))
    # the copy names the store in the clip's folder, outside its own: read back with that allowed
    back = read_native(convert_clip(clip, tmp_path / "copy", "native"), outside_allowed())
    assert back.open_frames.path.resolve() == (tmp_path / "clip" / "frames.obf").resolve()
    assert all(np.array_equal(a, b) for a, b in zip(back.frames(), clip.frames(), strict=True))
    assert all(np.array_equal(back.label_mask(i), clip.label_mask(i)) for i in range(clip.info.num_frames))
