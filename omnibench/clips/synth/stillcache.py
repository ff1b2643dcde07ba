"""Ray results of actors that stand still, kept from one frame to the next.

About a third of the actors of a preset do not move between two frames (pedestrians waiting
at the kerb, vehicles at the stop line). With a fixed camera the pixels such an actor covers,
its ray hits and its cast shadow are the same as in the previous frame, so they are reused
instead of traced again: exact, since every ray result depends only on the actor's own pose
(shading, which depends on time, is always recomputed). Only the previous frame's entries
are kept, so memory does not grow with clip length.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from omnibench.clips.synth.shapes import Pose
from omnibench.clips.synth.traffic import Track


class StillActors:
    """Per-actor results of the previous frame, keyed by ``(part, track id)`` and valid for one pose.

    Parameters
    ----------
    enabled : bool
        False disables reuse (a swaying camera, or benchmarks of the full ray work).
    """

    def __init__(self, enabled: bool = True) -> None:
        self.enabled = enabled
        self._before: dict[tuple[str, int], tuple[Pose, Any]] = {}
        self._now: dict[tuple[str, int], tuple[Pose, Any]] = {}

    def next_frame(self) -> None:
        """Start a frame: what was used or stored in the last frame becomes reusable, older entries go."""
        self._before, self._now = self._now, {}

    def lookup(self, part: str, tracks: list[Track], poses: list[Pose]) -> tuple[np.ndarray, dict[int, Any]]:
        """Actors (indices into ``tracks``) that need fresh results, and the reusable results of the others."""
        fresh: list[int] = []
        kept: dict[int, Any] = {}
        for i, (track, pose) in enumerate(zip(tracks, poses, strict=True)):
            entry = self._before.get((part, track.track_id)) if self.enabled else None
            if entry is not None and entry[0] == pose:
                kept[i] = entry[1]
                self._now[(part, track.track_id)] = entry
            else:
                fresh.append(i)
        return np.array(fresh, np.int64), kept

    def store(self, part: str, tracks: list[Track], poses: list[Pose], values: dict[int, Any]) -> None:
        """Keep the fresh results ``values`` (actor index -> result) for the next frame."""
        if not self.enabled:
            return
        for i, value in values.items():
            self._now[(part, tracks[i].track_id)] = (poses[i], value)


def split_by_owner(owner: np.ndarray, actors: np.ndarray, *arrays: np.ndarray) -> dict[int, tuple[np.ndarray, ...]]:
    """Slices of ``arrays`` per actor of ``actors`` (ascending), given ``owner`` sorted ascending."""
    bounds = np.searchsorted(owner, np.append(actors, actors[-1] + 1 if actors.size else 0))
    return {int(a): tuple(x[bounds[j]:bounds[j + 1]] for x in arrays) for j, a in enumerate(actors)}
