"""A SORT-style baseline: Kalman filter on box centre and size, Hungarian assignment (not in [P]).

Bewley et al. 2016 ("Simple Online and Realtime Tracking") in outline: a constant-velocity
Kalman filter per track on the box centre and size, a one-to-one Hungarian assignment
of predicted boxes to detections on IoU (or centre distance), confirmation after
``min_hits`` matches and deletion after more than ``max_age`` misses. Noise values are
this harness's own (RECON). The centre x is kept unwrapped and compared across the ERP
seam (``docs/reconstructions.md#erp-seam``); IoU is seam-aware (:func:`omnibench.camera.seam.iou_matrix`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Annotated, Any, Literal

import numpy as np
import pydantic

from omnibench import registry
from omnibench.camera.seam import Box, centre_distance_matrix, iou_matrix
from omnibench.detectors.base import Detection, DetectorOutput
from omnibench.trackers.assignment import assign
from omnibench.trackers.base import TrackListTracker, TrackState
from omnibench.trackers.geometry import FrameGeometry
from omnibench.trackers.noise import kalman_noise, with_noise_parameters

if TYPE_CHECKING:
    from filterpy.kalman import KalmanFilter

SizeModel = Literal["wh", "area_aspect"]
Cost = Literal["iou", "centre_distance"]
_MIN_SIZE = 1.0


def _size_measurement(box: Box, model: SizeModel) -> tuple[float, float]:
    """The two size components of the measurement: ``(w, h)`` or ``(area, w/h)``."""
    w, h = max(box.w, _MIN_SIZE), max(box.h, _MIN_SIZE)
    return (w, h) if model == "wh" else (w * h, w / h)


def _size_noise(s1: float, s2: float, sigma: float, model: SizeModel) -> tuple[float, float]:
    """Standard deviations of the two size components for a side-length spread ``sigma`` px.

    ``wh``: ``sigma`` on each side. ``area_aspect``: first-order propagation of ``sigma``
    on each side through ``s = w h`` and ``r = w / h``.
    """
    if model == "wh":
        return sigma, sigma
    w = np.sqrt(max(s1, _MIN_SIZE) * s2)
    h = max(s1, _MIN_SIZE) / w
    return sigma * np.hypot(w, h), sigma * np.hypot(1.0, s2) / h


@dataclass
class _SortTrack:
    kf: KalmanFilter
    birth_frame: int
    track_id: int | None = None
    hits: int = 1
    misses: int = 0
    predicted: tuple[float, float] | None = None
    detection_index: int | None = None
    box: Box | None = None


@registry.trackers.register("sort")
@with_noise_parameters
class SortTracker(TrackListTracker):
    """SORT-style baseline: Kalman on box centre and size, Hungarian assignment on IoU or centre distance.

    State ``[cx, cy, a, b, vcx, vcy, va, vb]`` with ``(a, b) = (w, h)`` or, as in SORT,
    ``(area, aspect)`` with the aspect held constant (no ``vb``). Only confirmed tracks
    (``min_hits`` matches) are reported; their ids count from 1 in order of confirmation.
    The reported box is the matched detection's, or the filter's box while coasting.

    Parameters
    ----------
    size_model : {"wh", "area_aspect"}
        Size part of the state: width and height, or SORT's area and aspect ratio.
    cost : {"iou", "centre_distance"}
        Assignment cost: ``1 - IoU`` (pairs below ``iou_min`` forbidden) or the centre
        distance (pairs beyond ``max_distance_px`` forbidden).
    iou_min : float
        Smallest IoU of an assigned pair.
    max_distance_px : float
        Largest centre distance of an assigned pair, px at W = 1280 (scaled with the width).
    min_hits : int
        Matches before a track is confirmed and reported.
    max_age : int
        A track is deleted after more than this many consecutive misses.
    sigma_size : float
        Side-length measurement noise, px.
    sigma_size_rate : float
        Side-length rate noise, px/frame.
    """

    display_name = "SORT-style baseline"
    method_kind = "baseline"

    def __init__(
        self,
        size_model: SizeModel = "wh",
        cost: Cost = "iou",
        iou_min: Annotated[float, pydantic.Field(ge=0, lt=1)] = 0.1,
        max_distance_px: Annotated[float, pydantic.Field(gt=0)] = 40.0,
        min_hits: Annotated[int, pydantic.Field(ge=1)] = 3,
        max_age: Annotated[int, pydantic.Field(ge=0)] = 5,
        sigma_size: Annotated[float, pydantic.Field(gt=0)] = 2.0,
        sigma_size_rate: Annotated[float, pydantic.Field(ge=0)] = 0.5,
        **noise: Any,
    ) -> None:
        self.size_model = size_model
        self.cost = cost
        self.iou_min = iou_min
        self.max_distance_px = max_distance_px
        self.min_hits = min_hits
        self.max_age = max_age
        self.sigma_size = sigma_size
        self.sigma_size_rate = sigma_size_rate
        self.noise = kalman_noise(**noise)
        self._dim = 8 if size_model == "wh" else 7
        self._start_tracking("sort")

    def update(self, output: DetectorOutput) -> list[TrackState]:
        """Predict, assign, update, confirm, start and delete tracks; return the confirmed ones."""
        geometry, dt = self._clock.advance(output)
        dets = output.detections
        for tr in self._tracks:
            self._predict(tr, dt)
        pairs = assign(self._cost(geometry, dets))
        used = {col for _, col in pairs}
        matched = {row for row, _ in pairs}
        for row, col in pairs:
            self._correct(self._tracks[row], col, dets[col], geometry)
        for row, tr in enumerate(self._tracks):
            if row not in matched:
                tr.misses += 1
        self._tracks = [tr for tr in self._tracks if tr.misses <= self.max_age]
        for j, d in enumerate(dets):
            if j not in used:
                self._tracks.append(self._born(output.frame_index, j, d))
        self._confirm(self.min_hits)
        return [self._state(tr, output.frame_index, geometry) for tr in self._tracks if tr.track_id is not None]

    # -- filter -------------------------------------------------------------------------------------------
    def _transition(self, dt: float) -> np.ndarray:
        f = np.eye(self._dim)
        for i in range(self._dim - 4):
            f[i, 4 + i] = dt
        return f

    def _process_noise(self, tr: _SortTrack, dt: float) -> np.ndarray:
        """White-acceleration noise on the centre, white-rate noise on the sizes (a random walk on the aspect)."""
        q = np.zeros((self._dim, self._dim))
        a2 = self.noise.sigma_a**2
        for p, v in ((0, 4), (1, 5)):
            q[p, p], q[p, v], q[v, p], q[v, v] = a2 * dt**4 / 4, a2 * dt**3 / 2, a2 * dt**3 / 2, a2 * dt**2
        r1, r2 = _size_noise(tr.kf.x[2], tr.kf.x[3], self.sigma_size_rate, self.size_model)
        q[2, 2], q[6, 6] = (r1 * dt) ** 2 / 4, (r1 * dt) ** 2
        if self.size_model == "wh":
            q[3, 3], q[7, 7] = (r2 * dt) ** 2 / 4, (r2 * dt) ** 2
        else:  # the aspect ratio has no rate in the state: a slow random walk
            q[3, 3] = (r2 * dt) ** 2
        return q

    def _measurement_noise(self, s1: float, s2: float) -> np.ndarray:
        n1, n2 = _size_noise(s1, s2, self.sigma_size, self.size_model)
        return np.diag([self.noise.sigma_z**2, self.noise.sigma_z**2, n1**2, n2**2])

    def _born(self, frame_index: int, index: int, det: Detection) -> _SortTrack:
        from filterpy.kalman import KalmanFilter  # filterpy imports scipy.stats: loaded with the first track

        kf = KalmanFilter(dim_x=self._dim, dim_z=4)
        s1, s2 = _size_measurement(det.box, self.size_model)
        kf.x = np.zeros(self._dim)
        kf.x[:4] = (det.centre[0], det.centre[1], s1, s2)
        kf.H = np.eye(4, self._dim)
        kf.R = self._measurement_noise(s1, s2)
        size_var = np.diag(kf.R)[2:4]
        rate_var = 4.0 * size_var[: self._dim - 6]  # size rates start at 0 with twice the size spread
        kf.P = np.diag([*np.diag(kf.R), self.noise.sigma_v0**2, self.noise.sigma_v0**2, *rate_var])
        return _SortTrack(kf, frame_index, detection_index=index, box=det.box)

    def _predict(self, tr: _SortTrack, dt: float) -> None:
        x = tr.kf.x
        for i in range(2, self._dim - 4):  # a size that would shrink below the minimum stops shrinking
            if x[i] + dt * x[4 + i] < _MIN_SIZE:
                x[4 + i] = 0.0
        tr.kf.predict(F=self._transition(dt), Q=self._process_noise(tr, dt))
        tr.predicted = (float(tr.kf.x[0]), float(tr.kf.x[1]))
        tr.detection_index = None

    def _correct(self, tr: _SortTrack, col: int, det: Detection, geometry: FrameGeometry) -> None:
        s1, s2 = _size_measurement(det.box, self.size_model)
        z = np.array([geometry.unwrap_near(det.centre[0], tr.kf.x[0]), det.centre[1], s1, s2])
        tr.kf.update(z, R=self._measurement_noise(s1, s2))
        tr.hits += 1
        tr.misses = 0
        tr.detection_index = col
        tr.box = det.box

    # -- boxes and costs ----------------------------------------------------------------------------------
    def _box(self, tr: _SortTrack) -> Box:
        """The filter's box around the unwrapped centre."""
        cx, cy, s1, s2 = tr.kf.x[:4]
        s1 = max(s1, _MIN_SIZE)
        if self.size_model == "wh":
            w, h = s1, max(s2, _MIN_SIZE)
        else:
            w = np.sqrt(s1 * max(s2, 1e-6))
            h = s1 / w
        return Box(float(cx - w / 2), float(cy - h / 2), float(w), float(h))

    def _cost(self, geometry: FrameGeometry, dets: tuple[Detection, ...]) -> np.ndarray:
        boxes = [self._box(tr) for tr in self._tracks]
        det_boxes = [d.box for d in dets]
        if self.cost == "iou":
            overlap = iou_matrix(boxes, det_boxes, geometry.period)
            return np.where(overlap >= max(self.iou_min, 1e-9), 1.0 - overlap, np.inf)
        dist = centre_distance_matrix(boxes, det_boxes, geometry.period)
        return np.where(dist <= self.max_distance_px * geometry.scale, dist, np.inf)

    def _state(self, tr: _SortTrack, frame_index: int, geometry: FrameGeometry) -> TrackState:
        x = tr.kf.x
        p = tr.kf.P
        pred = None if tr.predicted is None else (geometry.wrap(tr.predicted[0]), tr.predicted[1])
        return TrackState(
            track_id=tr.track_id,
            predicted=pred,
            estimated=(geometry.wrap(float(x[0])), float(x[1])),
            velocity=(float(x[4]), float(x[5])),
            detection_index=tr.detection_index,
            covariance=(float(p[0, 0]), float(p[0, 1]), float(p[1, 1])),
            age=frame_index - tr.birth_frame,
            misses=tr.misses,
            box=(tr.box if tr.detection_index is not None else self._box(tr)).normalised(geometry.period),
        )
