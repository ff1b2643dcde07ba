"""Synthetic-scene rendering speed (issue 4 acceptance 5): one 1280x640 dual-fisheye frame plus its
1280x640 ERP ground truth with 20 actors in view, and the ground-truth-only pass of the same frame;
and consecutive frames of the dense ``busy`` preset with every actor of the scene (~70, most far away;
actors that stand still reuse their ray results from the previous frame, as in a real run). ``busy``
holds the density the sunny preset had before it was calibrated to [P] Sec. V-A (about ten times the
paper's traffic), so it is the worst case of the shipped scenes.

The targets are >= 15 frames/s per core with 20 actors and >= 10 frames/s per core for the dense
preset (a 600-frame clip in <= 60 s, half of the main job's budget). Times are CPU time of this process (``time.process_time``)
with OpenCV on one thread, best of several rounds, so that other work on a shared machine inflates
them as little as possible. The numbers (and whether the target is met) go to ``extra_info``.
The ray tests run in compiled kernels (:mod:`omnibench.clips.synth.raykernels`); the last
benchmark measures them against the per-actor numpy path they reproduce, on the same rays.
"""

import time

import numpy as np
import pytest

from benchmarks.timing import best_ms
from omnibench.clips.synth.generate import SceneRun, resolve_scene
from omnibench.clips.synth.presets import scene_for

TARGET_FPS = 15.0
TARGET_PRESET_FPS = 10.0
FRAME = 20
PRESET_FRAMES = range(40, 50)


pytestmark = pytest.mark.usefixtures("one_opencv_thread")


@pytest.fixture(scope="module")
def scene_and_actors():
    run = SceneRun(resolve_scene(scene_for("busy"), 3.0, None, (1280, 640)), seed=1)
    alive = [t for t in run.tracks if t.first_frame <= FRAME <= t.last_frame]
    rendered = run.renderer.render(FRAME, alive, truth_only=True)
    visible = [h.track for h in rendered.actors if np.any(rendered.ids[h.footprint] == h.index)]
    foot = run.rig.foot

    def distance(t):
        j = FRAME - t.first_frame
        return float(np.hypot(t.x[j] - foot[0], t.z[j] - foot[1]))

    ranked = sorted(visible, key=distance)
    picks = [ranked[int(i)] for i in np.linspace(0, len(ranked) - 1, 20).round()]  # spread over 1..60 m
    assert len({t.track_id for t in picks}) == 20
    return run, picks


def _best_cpu_ms(fn, repeats):
    return best_ms(fn, repeats, clock=time.process_time)


def test_render_frame_with_20_actors(benchmark, scene_and_actors):
    run, actors = scene_and_actors
    run.renderer.still.enabled = False  # the same frame again and again: measure the full ray work, not reuse
    render = lambda: run.renderer.render(FRAME, actors)  # noqa: E731
    render()
    benchmark.pedantic(render, rounds=3, iterations=1)
    full_ms = _best_cpu_ms(render, 5)
    truth_ms = _best_cpu_ms(lambda: run.renderer.render(FRAME, actors, truth_only=True), 5)
    benchmark.extra_info.update({
        "cpu_ms_per_frame": round(full_ms, 1), "fps_per_core": round(1000.0 / full_ms, 2),
        "truth_only_cpu_ms": round(truth_ms, 1), "target_fps": TARGET_FPS,
        "meets_target": 1000.0 / full_ms >= TARGET_FPS,
    })
    assert truth_ms < full_ms  # the ground-truth-only pass skips the image and the shadows


def test_render_dense_preset_frames(benchmark):
    run = SceneRun(resolve_scene(scene_for("busy"), 6.0, None, (1280, 640)), seed=1)
    frames = [(k, [t for t in run.tracks if t.first_frame <= k <= t.last_frame]) for k in PRESET_FRAMES]
    assert min(len(alive) for _, alive in frames) >= 50  # the real load: the whole scene, not a chosen few

    def render_all():
        for k, alive in frames:
            run.renderer.render(k, alive)

    render_all()
    benchmark.pedantic(render_all, rounds=1, iterations=1)
    ms = _best_cpu_ms(render_all, 2) / len(frames)
    benchmark.extra_info.update({
        "cpu_ms_per_frame": round(ms, 1), "fps_per_core": round(1000.0 / ms, 2),
        "actors_per_frame": round(float(np.mean([len(a) for _, a in frames])), 1),
        "target_fps": TARGET_PRESET_FPS, "meets_target": 1000.0 / ms >= TARGET_PRESET_FPS,
    })


def test_compiled_ray_kernels_against_the_numpy_reference(benchmark, scene_and_actors):
    """The compiled camera-ray kernel against the per-actor numpy path it reproduces bit for bit (same rays)."""
    from omnibench.clips.synth.shapes import Pose
    from omnibench.clips.synth.tracing import ActorTable, pack_shape

    run, actors = scene_and_actors
    poses = [Pose(float(t.x[FRAME - t.first_frame]), float(t.z[FRAME - t.first_frame]),
                  float(t.heading[FRAME - t.first_frame])) for t in actors]
    shapes = [t.body.shape for t in actors]
    table = ActorTable(shapes, [pack_shape(s) for s in shapes], poses)
    rendered = run.renderer.render(FRAME, actors, truth_only=True)
    owner = np.concatenate([np.full(h.footprint.size, h.index - 1) for h in rendered.actors])
    dirs = np.take(run.renderer.erp.dirs, np.concatenate([h.footprint for h in rendered.actors]), axis=0)
    origin = run.rig.centre

    def reference():
        for a, (shape, pose) in enumerate(zip(shapes, poses, strict=True)):
            shape.trace(pose, origin, dirs[owner == a])

    kernel = lambda: table.trace(origin, owner, dirs)  # noqa: E731
    kernel()
    benchmark.pedantic(kernel, rounds=5, iterations=1)
    kernel_ms, reference_ms = _best_cpu_ms(kernel, 5), _best_cpu_ms(reference, 3)
    benchmark.extra_info.update({"rays": int(owner.size), "kernel_cpu_ms": round(kernel_ms, 2),
                                 "numpy_reference_cpu_ms": round(reference_ms, 2),
                                 "speed_up": round(reference_ms / kernel_ms, 1)})
