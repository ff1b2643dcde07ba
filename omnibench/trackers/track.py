"""Bookkeeping of one constant-velocity Kalman track (shared by ``paper_kalman`` and ``s3_multi``).

A track holds a filterpy filter in unwrapped x (``docs/reconstructions.md#erp-seam``), the last ``k + 1`` estimated
positions for the heading ([P] Sec. IV-A: "estimated positions in a few previous frames",
pre-filled with the first detection), the shape of its last box, and the counters a
:class:`~omnibench.trackers.base.TrackState` reports. It has no id while it is tentative
(see :class:`~omnibench.trackers.base.Lifecycle`).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING

from omnibench.camera.seam import Box
from omnibench.detectors.base import Detection
from omnibench.trackers import kalman
from omnibench.trackers.base import TrackState
from omnibench.trackers.geometry import BoxShape, FrameGeometry
from omnibench.trackers.noise import KalmanNoise

if TYPE_CHECKING:
    from filterpy.kalman import KalmanFilter


@dataclass
class KalmanTrack:
    """One live track.

    Parameters
    ----------
    kf : KalmanFilter
        State ``[x, vx, y, vy]``, x unwrapped.
    birth_frame : int
        Frame index of the first detection.
    history : deque of (x, y)
        Last estimated positions, oldest first (``maxlen`` = heading window + 1).
    shape : BoxShape
        Last matched box relative to its centre (moved with the track while it coasts).
    box : Box
        The matched detection's box (x in ``[0, W)``), reported in frames with a match.
    hits, misses : int
        Matched frames since birth; consecutive frames without a match.
    predicted : tuple of float or None
        This frame's prediction ``p_pred`` (x unwrapped); None in the birth frame.
    detection_index : int or None
        This frame's matched detection.
    occluded : bool
        Coasting through a merge of blobs (``s3_multi`` only).
    track_id : int or None
        Identity, given on confirmation; None while the track is tentative.
    """

    kf: KalmanFilter
    birth_frame: int
    history: deque
    shape: BoxShape
    box: Box
    hits: int = 1
    misses: int = 0
    predicted: tuple[float, float] | None = None
    detection_index: int | None = None
    occluded: bool = False
    track_id: int | None = None

    @classmethod
    def born(
        cls, frame_index: int, index: int, detection: Detection, geometry: FrameGeometry,
        *, window: int, noise: KalmanNoise,
    ) -> KalmanTrack:
        """A new tentative track on detection ``index``, velocity 0, history pre-filled with its centre."""
        x, y = detection.centre
        kf = kalman.constant_velocity_filter(x, y, sigma_z=noise.sigma_z, sigma_a=noise.sigma_a,
                                             sigma_v0=noise.sigma_v0)
        history = deque([(x, y)] * (window + 1), maxlen=window + 1)
        shape = BoxShape.around(detection.box, detection.centre, geometry)
        return cls(kf, frame_index, history, shape, detection.box.normalised(geometry.period), detection_index=index)

    @property
    def last_estimate(self) -> tuple[float, float]:
        """``p_est_{t-1}`` until :meth:`settle` runs, then ``p_est_t`` (x unwrapped)."""
        return self.history[-1]

    def predict(self, dt: float, sigma_a: float) -> tuple[float, float]:
        """Constant-velocity prediction ``p_pred`` (x unwrapped); clears the frame's match."""
        self.predicted = kalman.predict(self.kf, dt, sigma_a)
        self.detection_index = None
        return self.predicted

    def measurement(self, detection: Detection, geometry: FrameGeometry) -> tuple[float, float]:
        """The detection's centre with x unwrapped next to the prediction."""
        ref = self.predicted[0] if self.predicted is not None else self.last_estimate[0]
        return geometry.unwrap_near(detection.centre[0], ref), detection.centre[1]

    def matched(self, index: int, detection: Detection, geometry: FrameGeometry) -> None:
        """Record the match of this frame (the caller has already updated the filter)."""
        self.detection_index = index
        self.hits += 1
        self.misses = 0
        self.shape = BoxShape.around(detection.box, detection.centre, geometry)
        self.box = detection.box.normalised(geometry.period)

    def missed(self) -> None:
        """Coast on the prediction for this frame."""
        self.misses += 1

    def settle(self) -> None:
        """Append this frame's estimate to the heading history (after the update or the miss)."""
        self.history.append(kalman.position(self.kf))

    def state(self, frame_index: int, geometry: FrameGeometry) -> TrackState:
        """The :class:`TrackState` of this frame, x wrapped into ``[0, W)`` for ERP images (confirmed tracks only)."""
        if self.track_id is None:
            raise ValueError("a tentative track has no state to report")
        x, y = kalman.position(self.kf)
        pred = None if self.predicted is None else (geometry.wrap(self.predicted[0]), self.predicted[1])
        return TrackState(
            track_id=self.track_id,
            predicted=pred,
            estimated=(geometry.wrap(x), y),
            velocity=kalman.velocity(self.kf),
            detection_index=self.detection_index,
            covariance=kalman.position_covariance(self.kf),
            age=frame_index - self.birth_frame,
            misses=self.misses,
            box=self.box if self.detection_index is not None else self.shape.at((x, y), geometry),
        )
