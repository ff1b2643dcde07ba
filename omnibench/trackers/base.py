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
