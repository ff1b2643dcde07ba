"""Same preset and seed -> identical clip; another seed -> another scene."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from omnibench.clips.formats.native import read_native
from omnibench.clips.synth.generate import GENERATOR_VERSION, generate_clip
from omnibench.clips.synth.presets import scene_for

SMALL = {"seconds": 0.6, "fps": 5.0, "size": (256, 128)}


@pytest.fixture(scope="module")
def clips(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("synth")
    return {name: generate_clip(scene_for("sunny"), root / name, seed=seed, **SMALL)
            for name, seed in (("a", 7), ("b", 7), ("c", 8))}


def _frames(path: Path) -> list[np.ndarray]:
    return list(read_native(path).frames())


def test_same_seed_gives_byte_identical_annotations(clips: dict[str, Path]) -> None:
    assert clips["a"].read_bytes() == clips["b"].read_bytes()
    assert (clips["a"].parent / "clip.roi.png").read_bytes() == \
        (clips["b"].parent / "clip.roi.png").read_bytes()


def test_same_seed_gives_identical_frames_and_labels(clips: dict[str, Path]) -> None:
    fa, fb = _frames(clips["a"]), _frames(clips["b"])
    assert len(fa) == len(fb) == 3
    assert all(np.array_equal(x, y) for x, y in zip(fa, fb, strict=True))
    ca, cb = read_native(clips["a"]), read_native(clips["b"])
    for i in range(3):
        assert np.array_equal(ca.label_mask(i), cb.label_mask(i))


def test_different_seed_gives_a_different_scene(clips: dict[str, Path]) -> None:
    assert clips["a"].read_bytes() != clips["c"].read_bytes()
    fa, fc = _frames(clips["a"]), _frames(clips["c"])
    assert np.mean(np.abs(fa[0].astype(int) - fc[0].astype(int))) > 1.0


def test_clip_reads_back_as_a_dual_fisheye_clip(clips: dict[str, Path]) -> None:
    clip = read_native(clips["a"])
    info = clip.info
    assert info.projection == "dual_fisheye" and info.frame_size == (256, 128)
    assert info.reference_size == (256, 128) and info.exhaustive and info.has_track_ids
    assert info.camera["height_m"] == 3.0 and "lens" in info.camera
    assert info.camera["synthetic"]["generator"] == GENERATOR_VERSION
    assert info.num_frames == 3 and info.fps == 5.0
    labels = clip.label_mask(0)
    assert labels.shape == (128, 256) and set(np.unique(labels)) <= {0, 50, 85, 255}
    assert clip.roi is not None and clip.roi.shape == (128, 256)
    objects = [o for objs in clip.ground_truth.values() for o in objs]
    assert objects and all(o.cls in {"vehicle", "pedestrian", "cyclist", "wheelchair"} for o in objects)
    assert all(o.distance_m is not None and o.distance_m >= 0 for o in objects)
    assert all(0 < o.visibility <= 1 for o in objects)
    # every annotated (visible) object has object pixels in its box in the label image
    for o in clip.objects(0):
        x, y, w, h = (int(v) for v in o.box.as_tuple())
        cols = [c % 256 for c in range(x, x + w)]
        assert np.any(labels[y:y + h][:, cols] == 255)


def test_ground_truth_only_pass_matches_the_written_clip(clips: dict[str, Path]) -> None:
    from omnibench.clips.synth.generate import scene_ground_truth

    truth = scene_ground_truth(scene_for("sunny"), 7, **SMALL)
    written = read_native(clips["a"]).ground_truth
    assert sorted(truth) == sorted(written)
    for k, objects in truth.items():
        assert [(o.track_id, o.cls, o.box, o.distance_m) for o in objects] == \
            [(o.track_id, o.cls, o.box, o.distance_m) for o in written[k]]
