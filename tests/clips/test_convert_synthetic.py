"""``clips convert`` of a synthetic clip (frames in an omnibench frame store) to every foreign format.

The frames are written as lossless PNG images beside the annotation (docs/frames.md), so the converted clip
reads back with the very frames the detectors saw and the same ground truth.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from omnibench.clips.convert import FRAME_FOLDERS, convert_clip, output_targets
from omnibench.clips.formats.native import read_native
from omnibench.clips.formats.options import ReadOptions
from omnibench.clips.loader import open_clip
from omnibench.clips.synth.generate import generate_clip
from omnibench.clips.synth.presets import scene_for

#: Target format -> destination under the test folder (what ``convert_clip`` is given).
DESTINATIONS = {"mot": "seq", "coco": "clip.coco.json", "cvat": "clip.xml", "yolo": "yolo", "voc": "voc"}


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    folder = tmp_path_factory.mktemp("synthetic")
    return read_native(generate_clip(scene_for("sunny"), folder / "clip", seed=2, seconds=1.0, fps=10,
                                     size=(128, 64)))


def _boxes(clip) -> list[tuple]:
    return sorted((f, o.cls, o.track_id, *(round(v, 3) for v in (o.box.x, o.box.y, o.box.w, o.box.h))) for f, objs in clip.ground_truth.items()
                  for o in objs if not o.ignore)


@pytest.mark.parametrize("to", sorted(DESTINATIONS))
def test_a_frame_store_converts_with_its_frames_written_as_images(tmp_path: Path, synthetic, to: str) -> None:
    dst = tmp_path / DESTINATIONS[to]
    targets = output_targets(synthetic, dst, to)
    frames_folder = dst / FRAME_FOLDERS[to] if to in FRAME_FOLDERS else tmp_path / f"{dst.stem}_frames"
    assert frames_folder in [t.path for t in targets]
    convert_clip(synthetic, dst, to)
    pngs = sorted(frames_folder.glob("*.png"))
    assert [p.name for p in pngs] == [f"{i + 1:06d}.png" for i in range(synthetic.info.num_frames)]
    back = open_clip(dst, to if to != "coco" else None, options=ReadOptions(fps=synthetic.info.fps))
    assert back.info.num_frames == synthetic.info.num_frames
    assert all(np.array_equal(a, b) for a, b in zip(back.frames(), synthetic.frames(), strict=True))
    assert [b[:2] for b in _boxes(back)] == [b[:2] for b in _boxes(synthetic)]  # frames and classes
    if to not in ("yolo", "voc"):  # those keep no track ids
        assert [b[:3] for b in _boxes(back)] == [b[:3] for b in _boxes(synthetic)]


def test_native_still_points_at_the_store(tmp_path: Path, synthetic) -> None:
    assert all(t.what != "the frame images" for t in output_targets(synthetic, tmp_path / "copy", "native"))
    written = convert_clip(synthetic, tmp_path / "copy", "native")
    assert sorted(p.name for p in written.parent.iterdir() if p.is_dir()) == ["labels"]  # label masks, no frames
