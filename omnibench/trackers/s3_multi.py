"""The multi-object Kalman tracker of [S3] Sec. 5.4 and 5.8, with the harness's occlusion rule.

[S3] Sec. 5.4: in the prediction step a newly detected object gets a unique id; in the
correction step an object that leaves the frame has its information erased, and if it
re-enters it is a new object with a new id. [S3] Sec. 5.8: overlapping objects keep two
boxes through an occlusion. How the occlusion is kept is not written (RECON): when the
detection assigned to one track also holds the predicted centre of an unassigned track
whose predicted box overlaps the first one's, the detection is a merge; those tracks
coast on their predictions (no correction, no new track for the merged blob) for up to
``max_occluded`` frames and pick up their own detections again when the blob splits. Filter as in spec §5.3 (``kalman``
mode); positions compared across the ERP seam (spec §5.2).
"""

from __future__ import annotations

from typing import Annotated

import numpy as np
import pydantic

from omnibench import registry
from omnibench.camera.seam import centre_in_box, iou, wrapped_dx_array
from omnibench.detectors.base import DetectorOutput
from omnibench.trackers.assignment import assign
from omnibench.trackers.base import TrackListTracker, TrackState
from omnibench.trackers.geometry import FrameGeometry
from omnibench.trackers.track import KalmanTrack


@registry.trackers.register("s3_multi")
class S3MultiTracker(TrackListTracker):
    """[S3] multi-object Kalman tracker: new id per new object, erased on leaving, coasting through merges.

    Per frame: predict every track; assign tracks to detections by Hungarian assignment
    on the centre distance (gated); a detection whose box also holds the predicted centre
    of an unassigned track overlapping the assigned one is a merge, and all those tracks
    coast; correct the other matched tracks; erase tracks that left the image or missed
    too often; give every unassigned detection a new id.

    Parameters
    ----------
    max_distance_px : float
        Largest distance from a prediction to its detection, px at W = 1280 (scaled with the width).
    max_misses : int
        A track that is not occluded is erased after more than this many consecutive misses.
    max_occluded : int
        A track coasting through a merge is erased after more than this many consecutive misses.
    sigma_z : float
        Detection noise, px.
    sigma_a : float
        Acceleration noise, px/frame².
    sigma_v0 : float
        Initial velocity spread, px/frame.
    """

    display_name = "[S3] multi-object Kalman tracker"
    method_kind = "reconstruction"

    def __init__(
        self,
        max_distance_px: Annotated[float, pydantic.Field(gt=0)] = 30.0,
        max_misses: Annotated[int, pydantic.Field(ge=0)] = 5,
        max_occluded: Annotated[int, pydantic.Field(ge=0)] = 30,
        sigma_z: Annotated[float, pydantic.Field(gt=0)] = 1.5,
        sigma_a: Annotated[float, pydantic.Field(ge=0)] = 2.0,
        sigma_v0: Annotated[float, pydantic.Field(gt=0)] = 10.0,
    ) -> None:
        self.max_distance_px = max_distance_px
        self.max_misses = max_misses
        self.max_occluded = max_occluded
        self.sigma_z = sigma_z
        self.sigma_a = sigma_a
        self.sigma_v0 = sigma_v0
        self._start_tracking("s3_multi")

    def update(self, output: DetectorOutput) -> list[TrackState]:
        """Predict, detect merges, assign, correct, erase and start tracks; return every live track."""
        geometry, dt = self._clock.advance(output)
        dets = output.detections
        for tr in self._tracks:
            tr.predict(dt, self.sigma_a)
        pairs = assign(self._cost(output, geometry))
        merged_tracks, merged_dets = self._merges(pairs, output, geometry)
        pairs = [(row, col) for row, col in pairs if col not in merged_dets]
        for row, col in pairs:
            tr = self._tracks[row]
            tr.kf.update(np.array(tr.measurement(dets[col], geometry)))
            tr.matched(col, dets[col], geometry)
            tr.occluded = False
        matched = {row for row, _ in pairs}
        for row, tr in enumerate(self._tracks):
            if row in merged_tracks:
                tr.occluded = True
            if row not in matched:
                tr.missed()
            tr.settle()
        self._tracks = [tr for tr in self._tracks if self._alive(tr, geometry)]
        used = merged_dets | {col for _, col in pairs}
        for j, d in enumerate(dets):
            if j not in used:
                self._tracks.append(KalmanTrack.born(
                    self._next_id, output.frame_index, j, d, geometry, window=1,
                    sigma_z=self.sigma_z, sigma_a=self.sigma_a, sigma_v0=self.sigma_v0))
                self._next_id += 1
        return [tr.state(output.frame_index, geometry) for tr in self._tracks]

    def _merges(
        self, pairs: list[tuple[int, int]], output: DetectorOutput, geometry: FrameGeometry
    ) -> tuple[set[int], set[int]]:
        """Rows of the tracks coasting through a merge this frame, and the merged detections.

        A detection assigned to track ``U`` is a merge when an unassigned track's predicted
        centre lies inside it and that track's predicted box overlaps ``U``'s.
        """
        period = geometry.period
        assigned = {row for row, _ in pairs}
        free = [r for r in range(len(self._tracks)) if r not in assigned]
        boxes = [tr.shape.at(tr.predicted, geometry) for tr in self._tracks]
        merged_tracks: set[int] = set()
        merged_dets: set[int] = set()
        for row, col in pairs:
            box = output.detections[col].box
            hidden = [r for r in free if r not in merged_tracks
                      and centre_in_box(self._tracks[r].predicted, box, period) and iou(boxes[r], boxes[row], period) > 0]
            if hidden:
                merged_tracks.update([row, *hidden])
                merged_dets.add(col)
        return merged_tracks, merged_dets

    def _cost(self, output: DetectorOutput, geometry: FrameGeometry) -> np.ndarray:
        """Centre distances of the predictions to the detections, ``inf`` beyond the gate."""
        if not self._tracks or not output.detections:
            return np.zeros((len(self._tracks), len(output.detections)))
        det_x = np.array([d.centre[0] for d in output.detections], dtype=float)
        det_y = np.array([d.centre[1] for d in output.detections], dtype=float)
        pred = np.array([tr.predicted for tr in self._tracks], dtype=float)
        dx = wrapped_dx_array(det_x[None, :], pred[:, :1], geometry.period)
        dist = np.hypot(dx, det_y[None, :] - pred[:, 1:])
        return np.where(dist <= self.max_distance_px * geometry.scale, dist, np.inf)

    def _alive(self, tr: KalmanTrack, geometry: FrameGeometry) -> bool:
        """False once the track left the image ([S3] Sec. 5.4) or missed too often."""
        x, y = tr.kf.x[0], tr.kf.x[2]
        if not geometry.contains(float(x), float(y)):
            return False
        return tr.misses <= (self.max_occluded if tr.occluded else self.max_misses)
