"""The tracker of [P] Sec. IV: constant-velocity Kalman prediction, a rectangular search region, direction check.

[P] Sec. IV-A-B (algorithm) on filterpy's Kalman filter. What [P] leaves
open is a parameter with a RECON default (``docs/reconstructions.md#search-region``, ``docs/reconstructions.md#kalman-noise-and-update``, ``docs/reconstructions.md#erp-seam``): gate size, heading
window, noise, update style, track birth and death, conflicts between tracks, the seam.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Annotated, Any

import numpy as np
import pydantic

from omnibench import registry
from omnibench.camera.seam import wrapped_dx_array
from omnibench.detectors.base import DetectorOutput
from omnibench.errors import OmnibenchError
from omnibench.trackers import kalman
from omnibench.trackers.assignment import assign
from omnibench.trackers.base import Lifecycle, MaxCoast, NInit, TrackListTracker, TrackState
from omnibench.trackers.choices import Assignment, CandidateRule, GateShape, Mode
from omnibench.trackers.direction import angles_to_heading, choose_candidate, heading
from omnibench.trackers.geometry import FrameGeometry
from omnibench.trackers.noise import kalman_noise, with_noise_parameters
from omnibench.trackers.track import KalmanTrack


@registry.trackers.register("paper_kalman")
@with_noise_parameters
class PaperKalmanTracker(TrackListTracker):
    """[P] Sec. IV tracker: filterpy constant-velocity Kalman, rectangular search region, direction check.

    Per frame (``docs/reconstructions.md#search-region``): predict every track; gather the detections inside its search
    region ``|wrap(x_i - x_pred)| <= g_x``, ``|y_i - y_pred| <= g_y``; with several
    candidates apply ``candidate_rule``; update the track from the chosen detection;
    unmatched detections start tentative tracks, reported from their ``n_init``-th
    association on; a confirmed track dies after more than ``max_coast`` consecutive
    misses, a tentative one at its first (:class:`~omnibench.trackers.base.Lifecycle`,
    RECON). Gates are half-sizes given at W = 1280 and scaled with the width:
    ``g = max(gate_px * W/1280, previous box size)`` (RECON), and ``birth_gate_px`` while a
    track has fewer than two detections (velocity still 0 after [P]'s initialisation).

    Parameters
    ----------
    mode : {"kalman", "paper"}
        ``kalman``: standard Kalman correction with ``sigma_z`` and ``sigma_a``; ``paper``:
        [P]'s literal update (Q = 0, position replaced by the detection, velocity by the
        finite difference to the previous estimate).
    candidate_rule : {"direction_veto", "paper_direction"}
        Several candidates: drop those more than ``theta_max_deg`` off the heading and take
        the nearest (default, RECON), or take the one best aligned with the heading ([P], literal).
    assignment : {"greedy", "global"}
        ``greedy``: tracks choose in turn, oldest first; ``global``: Hungarian assignment on
        the gated, vetoed distance matrix (not in [P]; needs ``direction_veto``).
    gate_shape : {"rectangle", "ellipse"}
        ``rectangle``: [P]'s search region (Fig. 13) with the half-sizes below; ``ellipse``:
        the Kalman validation gate ``(z - Hx)ᵀ S⁻¹ (z - Hx) <= gate_chi2``, ``S = H P⁻ Hᵀ + R``
        (an alternative, not in [P]: ``docs/reconstructions.md#search-region``).
    gate_chi2 : float
        Threshold of the elliptical gate (9.21: χ², 2 degrees of freedom, 99 %).
    gate_px : float
        Half-size of the search region at W = 1280, px (RECON, ``docs/reconstructions.md#search-region``).
    birth_gate_px : float
        Half-size of the search region of tracks with fewer than two detections, px at W = 1280 (RECON).
    heading_frames : int
        ``k``: estimated positions back over which the heading is taken ([P] "a few"; RECON 3).
    theta_max_deg : float
        Veto angle of ``direction_veto``, degrees.
    v_min : float
        Mean speed over the heading window below which the heading is undefined, px/frame.
    n_init : int
        Associations (birth detection included) before a track is confirmed, given an id
        and reported (RECON, [P] leaves track birth open: ``docs/reconstructions.md#track-birth-and-deletion``; 1 reports every track from its birth).
    max_coast : int
        A confirmed track is deleted after more than this many consecutive misses (``docs/reconstructions.md#track-birth-and-deletion``
        ``N_miss``); a tentative one at its first miss (RECON).
    """

    display_name = "paper Kalman tracker ([P] Sec. IV)"
    method_kind = "paper"

    def __init__(
        self,
        mode: Mode = "kalman",
        candidate_rule: CandidateRule = "direction_veto",
        assignment: Assignment = "greedy",
        gate_shape: GateShape = "rectangle",
        gate_chi2: Annotated[float, pydantic.Field(gt=0)] = 9.21,
        gate_px: Annotated[float, pydantic.Field(gt=0)] = 15.0,
        birth_gate_px: Annotated[float, pydantic.Field(gt=0)] = 60.0,
        heading_frames: Annotated[int, pydantic.Field(ge=1, le=30)] = 3,
        theta_max_deg: Annotated[float, pydantic.Field(gt=0, le=180)] = 60.0,
        v_min: Annotated[float, pydantic.Field(ge=0)] = 0.5,
        n_init: NInit = 3,
        max_coast: MaxCoast = 5,
        **noise: Any,
    ) -> None:
        if assignment == "global" and candidate_rule != "direction_veto":
            raise OmnibenchError("paper_kalman.assignment",
                                 "'global' assignment needs candidate_rule 'direction_veto' (a cost matrix of distances)")
        self.mode = mode
        self.candidate_rule = candidate_rule
        self.assignment = assignment
        self.gate_shape = gate_shape
        self.gate_chi2 = gate_chi2
        self.gate_px = gate_px
        self.birth_gate_px = birth_gate_px
        self.heading_frames = heading_frames
        self.theta_max = math.radians(theta_max_deg)
        self.v_min = v_min
        self.lifecycle = Lifecycle(n_init, max_coast)
        self.noise = kalman_noise(**noise)
        if mode == "paper":  # [P]: the prediction is noise-free (w_t = 0)
            self.noise = dataclasses.replace(self.noise, sigma_a=0.0)
        self._start_tracking("paper_kalman")

    def update(self, output: DetectorOutput) -> list[TrackState]:
        """Predict, associate, update, start, confirm and delete tracks; return the confirmed ones."""
        geometry, dt = self._clock.advance(output)
        dets = output.detections
        for tr in self._tracks:
            tr.predict(dt, self.noise.sigma_a)
        det_x = np.array([d.centre[0] for d in dets], dtype=float)
        det_y = np.array([d.centre[1] for d in dets], dtype=float)
        gated, dist, deltas = self._gate(geometry, det_x, det_y)
        pairs = self._greedy(gated, dist, deltas) if self.assignment == "greedy" else self._global(gated, dist, deltas)
        used = set()
        for row, col in pairs:
            self._correct(self._tracks[row], col, output, geometry, dt)
            used.add(col)
        matched_rows = {row for row, _ in pairs}
        for row, tr in enumerate(self._tracks):
            if row not in matched_rows:
                tr.missed()
            tr.settle()
        self._tracks = [tr for tr in self._tracks if self.lifecycle.alive(tr.hits, tr.misses)]
        for j, d in enumerate(dets):
            if j not in used:
                self._tracks.append(KalmanTrack.born(output.frame_index, j, d, geometry, window=self.heading_frames,
                                                     noise=self.noise))
        self._confirm(self.lifecycle.n_init)
        return [tr.state(output.frame_index, geometry) for tr in self._tracks if tr.track_id is not None]

    def _gate(
        self, geometry: FrameGeometry, det_x: np.ndarray, det_y: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, list[np.ndarray | None]]:
        """Search-region mask and distances (tracks x detections), and each track's angles to its heading."""
        n_t, n_d = len(self._tracks), len(det_x)
        gated = np.zeros((n_t, n_d), dtype=bool)
        dist = np.full((n_t, n_d), np.inf)
        deltas: list[np.ndarray | None] = []
        for row, tr in enumerate(self._tracks):
            px, py = tr.predicted
            dx = wrapped_dx_array(det_x, px, geometry.period)
            dy = det_y - py
            gated[row] = self._inside_ellipse(tr, dx, dy) if self.gate_shape == "ellipse" else \
                self._inside_rectangle(tr, dx, dy, geometry)
            dist[row] = np.hypot(dx, dy)
            head = heading(tr.history, self.v_min)
            if head is None:
                deltas.append(None)
            else:
                ex, ey = tr.last_estimate
                deltas.append(angles_to_heading(wrapped_dx_array(det_x, ex, geometry.period), det_y - ey, head))
        return gated, dist, deltas

    def _inside_rectangle(self, tr: KalmanTrack, dx: np.ndarray, dy: np.ndarray, geometry: FrameGeometry) -> np.ndarray:
        """``|dx| <= g_x`` and ``|dy| <= g_y``, ``g = max(gate * W/1280, previous box size)`` (``docs/reconstructions.md#search-region``)."""
        half = (self.birth_gate_px if tr.hits < 2 else self.gate_px) * geometry.scale
        return (np.abs(dx) <= max(half, tr.shape.w)) & (np.abs(dy) <= max(half, tr.shape.h))

    def _inside_ellipse(self, tr: KalmanTrack, dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
        """Squared Mahalanobis distance of the innovations within ``gate_chi2`` (``docs/reconstructions.md#search-region``)."""
        h = tr.kf.H
        s_inv = np.linalg.inv(h @ tr.kf.P @ h.T + tr.kf.R)
        d2 = s_inv[0, 0] * dx * dx + 2.0 * s_inv[0, 1] * dx * dy + s_inv[1, 1] * dy * dy
        return d2 <= self.gate_chi2

    def _greedy(self, gated: np.ndarray, dist: np.ndarray, deltas: list[np.ndarray | None]) -> list[tuple[int, int]]:
        """Each track in turn (oldest first, tentative ones included) takes its chosen candidate among the detections still free."""
        free = np.ones(gated.shape[1], dtype=bool)
        pairs = []
        for row in range(len(self._tracks)):  # the list is in birth order
            cand = np.flatnonzero(gated[row] & free)
            d = deltas[row]
            pick = choose_candidate(self.candidate_rule, dist[row, cand], None if d is None else d[cand], self.theta_max)
            if pick is not None:
                col = int(cand[pick])
                free[col] = False
                pairs.append((row, col))
        return pairs

    def _global(self, gated: np.ndarray, dist: np.ndarray, deltas: list[np.ndarray | None]) -> list[tuple[int, int]]:
        """Hungarian assignment on distances; ``inf`` outside the gate and, for several candidates, beyond the veto."""
        cost = np.where(gated, dist, np.inf)
        for row, d in enumerate(deltas):
            if d is not None and gated[row].sum() > 1:
                cost[row, d > self.theta_max] = np.inf
        return assign(cost)

    def _correct(self, tr: KalmanTrack, col: int, output: DetectorOutput, geometry: FrameGeometry, dt: float) -> None:
        """Update ``tr`` from detection ``col``: Kalman correction or [P]'s replacement."""
        det = output.detections[col]
        zx, zy = tr.measurement(det, geometry)
        if self.mode == "kalman":
            tr.kf.update(np.array([zx, zy]))
        else:
            ex, ey = tr.last_estimate
            kalman.replace_state(tr.kf, zx, zy, (zx - ex) / dt, (zy - ey) / dt, self.noise.sigma_z)
        tr.matched(col, det, geometry)
