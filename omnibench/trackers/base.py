"""The tracker interface and the per-frame track state it reports.

[P] Sec. IV: a constant-velocity Kalman prediction, a search region around it, and an
update from the associated detection. Every tracker reports, per frame and per live
track, what the paper's tracking figures need (Figs. 14, 17, 18): the predicted
position before the update, the estimated position after it, and the matched
detection.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Annotated

from pydantic import Field

from omnibench.camera.seam import Box
from omnibench.clips.model import ClipInfo
from omnibench.detectors.base import DetectorOutput, MethodKind


@dataclass(frozen=True, slots=True)
class TrackState:
    """One live track in one frame.

    Parameters
    ----------
    track_id : int
        Identity, starting at 1 after every :meth:`Tracker.reset`.
    predicted : tuple of float or None
        ``p_pred``: position predicted before the update (None for a track born this frame).
    estimated : tuple of float
        ``p_est``: position after the update, x wrapped into ``[0, W)`` for ERP.
    velocity : tuple of float
        Estimated velocity, px/frame.
    detection_index : int or None
        Index into ``DetectorOutput.detections`` of the matched detection; None when coasting.
    covariance : tuple of float
        Position covariance ``(var_x, cov_xy, var_y)``, px².
    age : int
        Frames since birth (0 in the birth frame).
    misses : int
        Consecutive frames without a matched detection.
    box : Box or None
        Matched detection box, or the last box moved with the prediction when coasting.
    """

    track_id: int
    predicted: tuple[float, float] | None
    estimated: tuple[float, float]
    velocity: tuple[float, float]
    detection_index: int | None
    covariance: tuple[float, float, float]
    age: int
    misses: int
    box: Box | None = None


class Tracker(ABC):
    """Base class of all trackers (typed ``__init__`` parameters, numpydoc docstring)."""

    display_name: str = ""
    #: ``paper``, ``reconstruction``, ``baseline`` or ``other`` (:attr:`omnibench.detectors.base.Detector.method_kind`).
    method_kind: MethodKind = "other"

    @abstractmethod
    def reset(self, info: ClipInfo) -> None:
        """Drop every track and restart ids at 1 for a new clip."""

    @abstractmethod
    def update(self, output: DetectorOutput) -> list[TrackState]:
        """Advance one frame with the detector's output; return the live tracks."""


#: ``n_init``: associations (the birth detection included) before a track is confirmed and reported.
NInit = Annotated[int, Field(ge=1, le=30)]
#: ``max_coast``: frames a confirmed track may coast on its prediction without an association.
MaxCoast = Annotated[int, Field(ge=0, le=300)]

@dataclass(frozen=True, slots=True)
class Lifecycle:
    """When a track is confirmed (reported) and when it is deleted (RECON; [P] Sec. IV says neither).

    The simplest reading of [P] Sec. IV starts a track on every unassociated detection and deletes
    it after ``N_miss`` misses, but reports every track from its birth: on cluttered
    foreground (noise, shadows, light changes) every false detection then shows as a
    track that coasts for ``N_miss`` frames. omnibench instead (RECON, ``docs/reconstructions.md#track-birth-and-deletion``): a new track
    is *tentative* until it has ``n_init`` associations and is deleted at its first miss
    while tentative; only confirmed tracks are reported (and so evaluated), and they are
    deleted after more than ``max_coast`` consecutive misses. A clutter detection is
    reported only if clutter falls into the new track's search region in ``n_init - 1``
    consecutive frames.

    Parameters
    ----------
    n_init : int
        Associations (birth detection included) that confirm a track.
    max_coast : int
        Consecutive misses a confirmed track survives.
    """

    n_init: int
    max_coast: int

    def confirmed(self, hits: int) -> bool:
        """True once a track with ``hits`` associations is confirmed."""
        return hits >= self.n_init

    def alive(self, hits: int, misses: int, max_coast: int | None = None) -> bool:
        """True if a track with ``hits`` associations and ``misses`` consecutive misses is kept.

        ``max_coast`` overrides the lifecycle's own allowance for confirmed tracks
        (``s3_multi`` lets tracks hidden in a merge coast longer).
        """
        if not self.confirmed(hits):
            return misses == 0
        return misses <= (self.max_coast if max_coast is None else max_coast)


class TrackListTracker(Tracker):
    """A tracker that keeps a list of tracks, a frame clock and the next free id.

    Holds the bookkeeping every built-in tracker shares: ``_tracks``, ``_next_id`` (ids
    restart at 1) and a :class:`~omnibench.trackers.clock.FrameClock` named after the tracker,
    all cleared by :meth:`reset`.
    """

    def _start_tracking(self, name: str) -> None:
        """Set up the bookkeeping (call from ``__init__``)."""
        from omnibench.trackers.clock import FrameClock

        self._clock = FrameClock(name)
        self._tracks: list = []
        self._next_id = 1

    def reset(self, info: ClipInfo) -> None:
        """Drop every track and restart ids at 1."""
        self._clock.reset()
        self._tracks = []
        self._next_id = 1

    def _confirm(self, n_init: int) -> None:
        """Give the next ids, in list (birth) order, to tracks that reached ``n_init`` associations.

        The tracks must have ``track_id`` (None while tentative) and ``hits`` attributes.
        """
        for tr in self._tracks:
            if tr.track_id is None and tr.hits >= n_init:
                tr.track_id = self._next_id
                self._next_id += 1
