"""Generate a synthetic clip: frames, exact ground truth and label images.

``generate_clip(scene, out_dir, seed)`` writes into ``out_dir``:

* ``frames.obf`` (the packed lossless store, ``docs/frames.md``; ``frames.npy`` raw with
  ``raw_frames=True``; ``frames.mp4`` when the scene asks for lossy encoding):
  dual-fisheye frames as a THETA delivers them, or the frames of one downward fisheye lens
  when the scene has a ``rig`` (:mod:`~omnibench.clips.synth.fisheye_rig`);
* ``labels/000000.png`` ...: CDnet-coded label images in the reference frame of the ground
  truth (the ERP image for the THETA, the fisheye frame itself for the fisheye rig);
* ``clip.roi.png``: the region of interest (reference frame);
* ``clip.omnibench.json``: the native annotation file (:mod:`omnibench.clips.formats.native`),
  with the motion state of every object and the per-frame lighting record
  (``frame_conditions``: light change of the ground and lighting events).

The same scene, seed and :data:`GENERATOR_VERSION` give byte-identical annotations,
frame stores and frames (the packed and the raw store hold the same frames). Seeds drive three independent streams (layout, traffic, rendering) of
``numpy.random.SeedSequence(seed)``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from omnibench.camera.calibration import DualFisheyeCalibration
from omnibench.clips.formats.native import write_native
from omnibench.clips.model import ClipInfo, GroundTruthObject
from omnibench.clips.packed import codec
from omnibench.clips.synth.fisheye_rig import rig_lens, rig_mounting
from omnibench.clips.synth.framestore import FrameStore
from omnibench.clips.synth.layout import Intersection
from omnibench.clips.synth.render import FrameRenderer, RenderedFrame
from omnibench.clips.synth.rig import CameraRig
from omnibench.clips.synth.spec import SceneSpec
from omnibench.clips.synth.spec import resolve_scene as resolve_scene  # re-exported: it lived here before
from omnibench.clips.synth.traffic import Track, TrafficModel
from omnibench.clips.synth.truth import frame_objects, label_image
from omnibench.clips.synth.views import RayView
from omnibench.errors import OmnibenchError

#: Part of the runner's clip cache key: bump whenever output for a given (scene, seed) changes.
GENERATOR_VERSION = "synth-1.7"  # 1.7: frames in the packed store frames.obf (the frames themselves unchanged)
ANNOTATION_NAME = "clip.omnibench.json"


class SceneRun:
    """A scene instantiated for one seed: layout, camera, actors and renderer (no I/O).

    Parameters
    ----------
    scene : SceneSpec
        The scene (with its final ``seconds``, ``fps`` and sizes).
    seed : int
        Seed of all random choices.
    tracks : list of Track, optional
        Use these actors instead of simulating traffic (tests place actors by hand).
    """

    def __init__(self, scene: SceneSpec, seed: int, tracks: list[Track] | None = None) -> None:
        if seed < 0:
            raise OmnibenchError("seed", f"must be a non-negative integer, got {seed}")
        self.scene, self.seed = scene, seed
        layout_seq, traffic_seq, render_seq = np.random.SeedSequence(seed).spawn(3)
        if scene.traffic.stream:
            traffic_seq = np.random.SeedSequence(seed, spawn_key=(1, scene.traffic.stream))
        layout_rng, traffic_rng = np.random.default_rng(layout_seq), np.random.default_rng(traffic_seq)
        render_rng = np.random.default_rng(render_seq)
        self.site = Intersection(scene.layout, layout_rng)
        sway_phase = tuple(render_rng.uniform(0, 2 * np.pi, 2))
        self.num_frames = frame_count(scene)
        if tracks is None:
            tracks = TrafficModel(self.site, scene.traffic, traffic_rng).simulate(scene.seconds, scene.fps)
        self.tracks = sorted(tracks, key=lambda t: (t.first_frame, t.track_id))
        if scene.rig is None:  # the THETA: dual-fisheye frames, ground truth in the ERP reference frame
            self.rig = CameraRig(scene.camera, sway_phase)
            self.calib = DualFisheyeCalibration.default(scene.frame_size)
            self.lens = None
            out_view, truth_view = RayView.fisheye(self.calib, scene.erp_size), RayView.erp(scene.erp_size)
            self.frame_size, self.truth_size = tuple(scene.frame_size), tuple(scene.erp_size)
        else:  # one fisheye lens: its frame is the reference frame of the ground truth
            self.rig = CameraRig(rig_mounting(scene.camera, scene.rig), sway_phase)
            self.lens = rig_lens(scene.rig)
            out_view = truth_view = RayView.single_fisheye(self.lens, scene.erp_size)
            self.frame_size = self.truth_size = tuple(scene.rig.image_size)
        self.renderer = FrameRenderer(scene, self.site, self.rig, out_view, truth_view, render_rng)

    def frames(self, truth_only: bool = False) -> Iterator[tuple[int, RenderedFrame, tuple[GroundTruthObject, ...]]]:
        """Render the clip frame by frame: ``(index, rendered frame, ground-truth objects)``.

        ``truth_only`` renders only what the objects' ground truth needs (no image, no
        shadows); the objects are identical to a full render's.
        """
        alive: list[Track] = []
        pending = iter(self.tracks)
        nxt = next(pending, None)
        for k in range(self.num_frames):
            while nxt is not None and nxt.first_frame <= k:
                alive.append(nxt)
                nxt = next(pending, None)
            alive = [t for t in alive if t.last_frame >= k]
            rendered = self.renderer.render(k, alive, truth_only=truth_only)
            yield k, rendered, frame_objects(rendered, k, self.rig, self.truth_size[0], self.scene.annotate_max_m,
                                             self.scene.fps, periodic=self.lens is None)

    def info(self, frames_name: str) -> ClipInfo:
        """The clip description written into the annotation file."""
        s = self.scene
        synthetic = {"scene": s.name, "seed": self.seed, "generator": GENERATOR_VERSION,
                     "tilt_deg": s.camera.tilt_deg, "sway_deg": s.camera.sway_deg}
        if self.lens is None:
            projection = "dual_fisheye"
            camera = {"height_m": s.camera.height_m, "lens": self.calib.to_mapping(), "synthetic": synthetic}
        else:  # a single-fisheye clip is a perspective clip with a fisheye block (omnibench.clips.camera)
            projection = "perspective"
            synthetic = {**synthetic, "rig": "fisheye", "tilt_deg": self.lens.tilt_deg}
            camera = {"height_m": self.lens.height_m, "fisheye": self.lens.to_mapping(), "synthetic": synthetic}
        return ClipInfo(
            clip_id=f"{s.name}-seed{self.seed}",
            fps=float(s.fps),
            frame_size=self.frame_size,
            num_frames=self.num_frames,
            projection=projection,
            camera=camera,
            reference_size=self.truth_size,
            exhaustive=True,
            has_track_ids=True,
            source=f"synthetic:{s.name}:seed={self.seed}:{GENERATOR_VERSION}:{frames_name}",
        )


def frame_count(scene: SceneSpec) -> int:
    """The number of frames a clip of ``scene`` has (its seconds times its frame rate, at least 1)."""
    return max(1, int(round(scene.seconds * scene.fps)))


def generate_clip(scene: SceneSpec | Mapping[str, Any], out_dir: str | Path, seed: int, seconds: float | None = None,
                  fps: float | None = None, size: tuple[int, int] | None = None,
                  progress: Callable[[int], None] | None = None, raw_frames: bool = False) -> Path:
    """Render a synthetic clip into ``out_dir`` and return the annotation file's path.

    Parameters
    ----------
    scene : SceneSpec or mapping
        The scene (a preset from :func:`omnibench.clips.synth.presets.scene_for`).
    out_dir : str or Path
        Folder to write (created; existing clip files are overwritten).
    seed : int
        Seed (non-negative).
    seconds, fps : float, optional
        Override the scene's length and frame rate.
    size : tuple of int, optional
        ``(W, H)`` of the dual-fisheye frames and of the ERP reference frame (of the fisheye
        frames for the fisheye rig).
    progress : callable, optional
        Called with the number of frames done after each frame.
    raw_frames : bool
        Write the raw ``frames.npy`` array (``W·H·3`` bytes a frame) instead of the packed
        store ``frames.obf``; the same frames (ignored for a lossy scene).
    """
    scene = resolve_scene(scene, seconds, fps, size)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    run = SceneRun(scene, int(seed))
    ground_truth: dict[int, tuple[GroundTruthObject, ...]] = {}
    roi = run.renderer.roi
    bank = run.renderer.noise.bank
    level = codec.LEVEL if run.rig.sways else codec.FIXED_CAMERA_LEVEL  # docs/frames.md
    with FrameStore(out, scene.fps, run.frame_size, lossy=scene.sensor.lossy, num_frames=run.num_frames,
                    raw=raw_frames, bank_shape=bank.shape if bank is not None else None, level=level) as store:
        for k, rendered, objects in run.frames():
            if objects:
                ground_truth[k] = objects
            store.write(rendered.sensor, label_image(rendered, roi, run.truth_size))
            if progress is not None:
                progress(k + 1)
    roi_mask = (roi.reshape(run.truth_size[1], run.truth_size[0]) * 255).astype(np.uint8)
    return write_native(out / ANNOTATION_NAME, run.info(store.frames_name), ground_truth,
                        frames=out / store.frames_name, labels=store.labels_dir, roi=roi_mask,
                        frame_conditions=run.renderer.frame_conditions(run.num_frames))


def scene_ground_truth(scene: SceneSpec | Mapping[str, Any], seed: int, seconds: float | None = None,
                       fps: float | None = None, size: tuple[int, int] | None = None
                       ) -> dict[int, tuple[GroundTruthObject, ...]]:
    """The objects :func:`generate_clip` would annotate, without rendering or writing frames."""
    run = SceneRun(resolve_scene(scene, seconds, fps, size), int(seed))
    return {k: objects for k, _, objects in run.frames(truth_only=True) if objects}
