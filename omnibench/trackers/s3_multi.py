"""The multi-object Kalman tracker of [S3] Sec. 5.4 and 5.8, with the harness's occlusion rule.

[S3] Sec. 5.4: in the prediction step a newly detected object gets a unique id; in the
correction step an object that leaves the frame has its information erased, and if it
re-enters it is a new object with a new id. [S3] Sec. 5.8: overlapping objects keep two
boxes through an occlusion. How the occlusion is kept is not written (RECON): when the
detection assigned to one track also holds the predicted centre of an unassigned track
whose predicted box overlaps the first one's, the detection is a merge; those tracks
coast on their predictions (no correction, no new track for the merged blob) for up to
``max_occluded`` frames and pick up their own detections again when the blob splits. Filter as in ``docs/reconstructions.md#kalman-noise-and-update`` (``kalman``
mode); positions compared across the ERP seam (``docs/reconstructions.md#erp-seam``). [S3] gives every new object an id at once; here a new
track is tentative until ``n_init`` associations and only confirmed tracks are reported, can hide in a merge and get
an id (:class:`~omnibench.trackers.base.Lifecycle`, RECON).
"""

from __future__ import annotations

from typing import Annotated, Any

import numpy as np
import pydantic

from omnibench import registry
from omnibench.camera.seam import centre_in_box, iou, wrapped_dx_array
from omnibench.detectors.base import DetectorOutput
from omnibench.trackers.assignment import assign
from omnibench.trackers.base import Lifecycle, MaxCoast, NInit, TrackListTracker, TrackState
from omnibench.trackers.geometry import FrameGeometry
from omnibench.trackers.noise import kalman_noise, with_noise_parameters
from omnibench.trackers.track import KalmanTrack


@registry.trackers.register("s3_multi")
@with_noise_parameters
class S3MultiTracker(TrackListTracker):
    """[S3] multi-object Kalman tracker: new id per new object, erased on leaving, coasting through merges.

    Per frame: predict every track; assign tracks to detections by Hungarian assignment
    on the centre distance (gated); a detection whose box also holds the predicted centre
    of an unassigned confirmed track overlapping the assigned one is a merge, and all those
    tracks coast; correct the other matched tracks; erase tracks that left the image or
    missed too often; start a tentative track on every unassigned detection; give the
    next id to every track that reached ``n_init`` associations; report the confirmed ones.

    Parameters
    ----------
    max_distance_px : float
        Largest distance from a prediction to its detection, px at W = 1280 (scaled with the width).
    n_init : int
        Associations (birth detection included) before a track is confirmed, given an id
        and reported (RECON; 1 gives [S3]'s id for every new detection at once).
    max_coast : int
        A confirmed track that is not occluded is erased after more than this many
        consecutive misses; a tentative one at its first miss (RECON).
    max_occluded : int
        A confirmed track coasting through a merge is erased after more than this many consecutive misses.
    """

    display_name = "[S3] multi-object Kalman tracker"
    method_kind = "reconstruction"

    def __init__(
        self,
        max_distance_px: Annotated[float, pydantic.Field(gt=0)] = 30.0,
        n_init: NInit = 3,
        max_coast: MaxCoast = 5,
        max_occluded: MaxCoast = 30,
        **noise: Any,
    ) -> None:
        self.max_distance_px = max_distance_px
        self.lifecycle = Lifecycle(n_init, max_coast)
        self.max_occluded = max_occluded
        self.noise = kalman_noise(**noise)
        self._start_tracking("s3_multi")

    def update(self, output: DetectorOutput) -> list[TrackState]:
        """Predict, detect merges, assign, correct, erase, start and confirm tracks; return the confirmed ones."""
        geometry, dt = self._clock.advance(output)
        dets = output.detections
        for tr in self._tracks:
            tr.predict(dt, self.noise.sigma_a)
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
                self._tracks.append(KalmanTrack.born(output.frame_index, j, d, geometry, window=1, noise=self.noise))
        self._confirm(self.lifecycle.n_init)
        return [tr.state(output.frame_index, geometry) for tr in self._tracks if tr.track_id is not None]

    def _merges(
        self, pairs: list[tuple[int, int]], output: DetectorOutput, geometry: FrameGeometry
    ) -> tuple[set[int], set[int]]:
        """Rows of the tracks coasting through a merge this frame, and the merged detections.

        A detection assigned to track ``U`` is a merge when an unassigned confirmed track's
        predicted centre lies inside it and that track's predicted box overlaps ``U``'s (a
        tentative track, often clutter, never hides an object's detection).
        """
        period = geometry.period
        assigned = {row for row, _ in pairs}
        free = [r for r, tr in enumerate(self._tracks) if r not in assigned and tr.track_id is not None]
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
        return self.lifecycle.alive(tr.hits, tr.misses, self.max_occluded if tr.occluded else None)
