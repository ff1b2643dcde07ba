"""Reusing still actors' ray results (``stillcache``) gives exactly the frames of a fresh render."""

from __future__ import annotations

import numpy as np

from omnibench.clips.synth.generate import SceneRun, resolve_scene
from omnibench.clips.synth.presets import scene_for
from omnibench.clips.synth.shapes import Pose


def _frames(reuse: bool, frames: range):
    run = SceneRun(resolve_scene(scene_for("sunny"), 2.0, None, (320, 160)), seed=4)
    run.renderer.still.enabled = reuse
    out = []
    for k in frames:
        alive = [t for t in run.tracks if t.first_frame <= k <= t.last_frame]
        out.append((run.renderer.render(k, alive), alive))
    return out


def test_consecutive_frames_equal_with_and_without_reuse():
    frames = range(0, 12)
    reused, fresh = _frames(True, frames), _frames(False, frames)
    still = 0
    for (a, alive), (b, _) in zip(reused, fresh, strict=True):
        assert np.array_equal(a.image, b.image)
        assert np.array_equal(a.ids, b.ids)
        assert np.array_equal(a.shadow, b.shadow)
        assert [(h.index, h.track.track_id) for h in a.actors] == [(h.index, h.track.track_id) for h in b.actors]
        for ha, hb in zip(a.actors, b.actors, strict=True):
            assert np.array_equal(ha.footprint, hb.footprint)
            assert np.array_equal(ha.full_pixels, hb.full_pixels)
        still += sum(1 for t in alive if t.first_frame < frames[-1] and len(t.x) > 1 and t.x[0] == t.x[1])
    assert still > 0  # the scene does hold actors that stand still, so reuse was exercised


def test_entries_follow_the_pose_and_expire():
    run = SceneRun(resolve_scene(scene_for("sunny"), 1.0, None, (320, 160)), seed=4)
    cache = run.renderer.still
    track = run.tracks[0]
    pose = Pose(1.0, 2.0, 0.5)
    cache.next_frame()
    cache.store("part", [track], [pose], {0: ("value",)})
    cache.next_frame()
    fresh, kept = cache.lookup("part", [track], [Pose(1.0, 2.0, 0.5)])
    assert fresh.size == 0 and kept == {0: ("value",)}
    cache.next_frame()  # reused in the last frame: still available
    fresh, kept = cache.lookup("part", [track], [Pose(1.0, 2.0 + 1e-12, 0.5)])
    assert fresh.tolist() == [0] and kept == {}  # moved, however little: traced again
    cache.next_frame()
    fresh, _ = cache.lookup("part", [track], [pose])
    assert fresh.tolist() == [0]  # not used in the last frame: forgotten
