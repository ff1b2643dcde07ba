"""Small synthetic clips on disk for the clips tests: a video or image folder plus ground truth."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from omnibench.camera.seam import Box
from omnibench.clips.formats.native import write_native
from omnibench.clips.formats.options import ReadOptions
from omnibench.clips.formats.paths import PathRule
from omnibench.clips.model import ClipInfo, GroundTruthObject


def outside_allowed(**options) -> ReadOptions:
    """Read options letting a clip's files name paths outside its folder (a converted file names the frames of its
    source, beside it; docs/formats.md)."""
    return ReadOptions(paths=PathRule(allow_outside=True), **options)


def write_video(path: Path, num_frames: int, size: tuple[int, int], fps: float = 15.0, seed: int = 0) -> Path:
    """An FFV1/MJPG video whose frame ``i`` is filled with grey level ``i % 256`` plus noise."""
    fourcc = "FFV1" if path.suffix == ".mkv" else "MJPG"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), fps, size)
    assert writer.isOpened()
    rng = np.random.default_rng(seed)
    noise = rng.integers(0, 20, (size[1], size[0], 3), dtype=np.uint8)
    for i in range(num_frames):
        writer.write(np.full((size[1], size[0], 3), i % 200, np.uint8) + noise)
    writer.release()
    return path


def write_images(folder: Path, num_frames: int, size: tuple[int, int], pattern: str = "%06d.png",
                 first: int = 0) -> Path:
    """An image folder, frame ``i`` named ``pattern % (i + first)``."""
    folder.mkdir(parents=True, exist_ok=True)
    for i in range(num_frames):
        cv2.imwrite(str(folder / (pattern % (i + first))), np.full((size[1], size[0], 3), i * 7 % 256, np.uint8))
    return folder


def moving_objects(num_frames: int, size: tuple[int, int], periodic: bool, seed: int = 0
                   ) -> dict[int, tuple[GroundTruthObject, ...]]:
    """Three tracks of different classes with fractional boxes; one wraps across the ERP seam when periodic."""
    rng = np.random.default_rng(seed)
    w, h = size
    gt: dict[int, list[GroundTruthObject]] = {}
    for i in range(num_frames):
        objs = [GroundTruthObject(1, "vehicle", Box(10.25 + 2.5 * i, h * 0.5, 30.5, 15.125),
                                  distance_m=round(12.0 - 0.1 * i, 3), visibility=0.75,
                                  ground_velocity=(1.5, -0.25 * i)),
                GroundTruthObject(7, "pedestrian", Box(round(float(rng.uniform(0, w / 2)), 3), 5.5, 6.0, 18.0),
                                  group_id=3, subclass="adult")]
        if i % 3 != 2:  # a track with gaps: present two frames out of three
            x = (w - 20.0 + 3.0 * i) % w if periodic else 40.0
            objs.append(GroundTruthObject(12, "cyclist", Box(round(x, 3), 20.0, 25.0, 12.0), ignore=(i == 4)))
        gt[i] = objs
    return {k: tuple(v) for k, v in gt.items()}


def native_clip(folder: Path, num_frames: int = 12, size: tuple[int, int] = (160, 80),
                projection: str = "equirect", frames: str = "frames.mkv") -> Path:
    """A native clip: video (or image folder when ``frames`` has no suffix) plus ``clip.omnibench.json``."""
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / frames
    if target.suffix:
        write_video(target, num_frames, size)
    else:
        write_images(target, num_frames, size)
    info = ClipInfo("synthetic-test", 15.0, size, num_frames, projection,
                    camera={}, evaluated_frames=(2, num_frames), exhaustive=True)
    gt = moving_objects(num_frames, size, periodic=projection != "perspective")
    return write_native(folder / "clip.omnibench.json", info, gt, frames=frames)


def same_objects(a: dict, b: dict, tol: float, fields: tuple[str, ...] = ("track_id", "cls")) -> None:
    """Assert two ground-truth mappings hold the same boxes (to ``tol`` px) and the same ``fields``."""
    assert sorted(a) == sorted(b)
    for frame in a:
        ka = sorted(a[frame], key=lambda o: o.track_id)
        kb = sorted(b[frame], key=lambda o: o.track_id)
        assert len(ka) == len(kb), frame
        for oa, ob in zip(ka, kb, strict=True):
            for f in fields:
                assert getattr(oa, f) == getattr(ob, f), (frame, f, oa, ob)
            assert np.allclose(oa.box.as_tuple(), ob.box.as_tuple(), atol=tol, rtol=0), (frame, oa.box, ob.box)
