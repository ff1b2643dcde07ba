"""Real run directories made by the runner on a small hand-made clip (reporting and gate tests).

The clip is an equirectangular scene of 96 frames (480x240) with a static textured
background and three moving objects of known class and ground distance (a vehicle that
crosses the seam, a pedestrian, a cyclist), written in the native format with CDnet
label images. The runner runs real detectors and the paper's tracker on it, and the
evaluation writes ``metrics.json``: every number in the reports comes from there.
"""

from __future__ import annotations

import os
import textwrap
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import cv2
import numpy as np

from omnibench.camera.seam import Box
from omnibench.clips.formats.native import write_native
from omnibench.clips.model import ClipInfo, GroundTruthObject

W, H, FRAMES, FPS = 480, 240, 96, 15.0
# (track id, class, start x, y, w, h, speed px/frame, intensity, distance m)
OBJECTS = ((1, "vehicle", 300.0, 120.0, 40.0, 22.0, 3.0, 235, 8.0),
           (2, "pedestrian", 60.0, 130.0, 8.0, 20.0, 1.0, 20, 13.0),
           (3, "cyclist", 200.0, 110.0, 14.0, 16.0, -2.0, 250, 22.0))


def write_scene_clip(folder: Path, clip_id: str = "scene", scene_objects: tuple = OBJECTS, *,
                     noise_seed: int | None = None, noise: int = 4) -> Path:
    """Write the hand-made clip (PNG frames, CDnet labels, native annotation); return the annotation path.

    ``scene_objects`` are rows like those of :data:`OBJECTS` (the scene's three objects by default). Each frame
    gets sensor noise, uniform in ``[0, noise)`` grey levels, drawn from the generator of the background (seed 7)
    by default, or from its own generator seeded ``noise_seed``: the same scene (background, objects, ground truth)
    recorded again with other noise, as a rerun with another seed.
    """
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "frames").mkdir(exist_ok=True)
    (folder / "labels").mkdir(exist_ok=True)
    rng = np.random.default_rng(7)
    background = cv2.GaussianBlur(rng.integers(60, 180, (H, W), dtype=np.uint8), (0, 0), 3)
    background = cv2.cvtColor(background, cv2.COLOR_GRAY2BGR)
    noise_rng = rng if noise_seed is None else np.random.default_rng(noise_seed)
    ground_truth: dict[int, list[GroundTruthObject]] = {}
    for f in range(FRAMES):
        frame = background.copy()
        label = np.zeros((H, W), np.uint8)
        objects = []
        for track_id, cls, x0, y, w, h, speed, value, distance in scene_objects:
            x = (x0 + speed * f) % W
            for dx in (0.0, -W):  # draw the part that continues at the left edge too
                x_a, x_b = round(x + dx), round(x + dx + w)
                if x_b <= 0:
                    continue
                sl = (slice(round(y), round(y + h)), slice(max(0, x_a), min(W, x_b)))
                frame[sl] = value
                label[sl] = 255
            objects.append(GroundTruthObject(track_id=track_id, cls=cls, box=Box(x, y, w, h), distance_m=distance))
        frame = cv2.add(frame, noise_rng.integers(0, noise, frame.shape, dtype=np.uint8))
        cv2.imwrite(str(folder / "frames" / f"{f:06d}.png"), frame)
        cv2.imwrite(str(folder / "labels" / f"{f:06d}.png"), label)
        ground_truth[f] = objects
    info = ClipInfo(clip_id=clip_id, fps=FPS, frame_size=(W, H), num_frames=FRAMES, projection="equirect",
                    exhaustive=True, has_track_ids=True, source=str(folder))
    return write_native(folder / "clip.omnibench.json", info, ground_truth, frames=folder / "frames",
                        labels=folder / "labels")


def settings_block(folder: Path, formats: str = "[]") -> str:
    """The evaluation, report and output sections the scene configs share (runs go under ``folder/runs``)."""
    return textwrap.dedent(f"""\
        evaluation:
          bootstrap: 50
          warmup_frames: 10
          timing_warmup_frames: 2
        report:
          formats: {formats}
        output:
          runs_dir: {folder / 'runs'}
        """)


def scene_config(folder: Path, clip: Path, *, name: str = "scene", clip_id: str = "scene",
                 proposed_params: str = "{}", formats: str = "[]") -> Path:
    """A config running the proposed detector (with the paper's tracker) and MOG2 on the clip."""
    text = textwrap.dedent(f"""\
        name: {name}
        clips:
          - path: {clip}
            id: {clip_id!r}
        detectors:
          - name: proposed
            params: {proposed_params}
          - name: mog2
        trackers:
          - name: paper_kalman
            detectors: [proposed]
        """) + settings_block(folder, formats)
    path = folder / f"{name}.yaml"
    path.write_text(text)
    return path


@contextmanager
def cache_at(path: Path) -> Iterator[None]:
    old = os.environ.get("OMNIBENCH_CACHE")
    os.environ["OMNIBENCH_CACHE"] = str(path)
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("OMNIBENCH_CACHE", None)
        else:
            os.environ["OMNIBENCH_CACHE"] = old


def make_run(folder: Path, *, noise_seed: int | None = None, noise: int = 4, **config) -> Path:
    """Run the scene config with the runner (one worker) and return the run directory.

    ``noise_seed`` and ``noise`` are those of :func:`write_scene_clip`; ``config`` those of :func:`scene_config`.
    """
    from omnibench.api import run

    clip = write_scene_clip(folder / "clip", clip_id=config.get("clip_id", "scene"), noise_seed=noise_seed,
                            noise=noise)
    with cache_at(folder / "cache"):
        outcome = run(scene_config(folder, clip, **config), workers=1, executor="local")
    assert outcome.status == "finished", outcome.failures
    return Path(outcome.run_dir)
