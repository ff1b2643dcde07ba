"""The evaluation entry points the runner calls (spec ``algorithms.md`` §7; issue 8).

* :func:`evaluate_job` scores one job (a clip through one detector, optionally one
  tracker) from its record tables and returns a picklable :class:`JobEvaluation` that
  keeps *counts* (per-object detection counts, TP/FP, pixel confusion, CLEAR and HOTA
  counts, raw stage times) and the per-frame match table;
* :func:`combine` pools the jobs of a run per method label, by summing counts and
  pooling objects (never by averaging rates, as TrackEval combines sequences), and
  returns the typed :class:`~omnibench.evaluation.results.RunEvaluation` that is saved as
  ``metrics.json`` (schema: ``docs/metrics.md``).

Both call the registered metric families (:mod:`omnibench.evaluation.families`), built
from the run's :class:`~omnibench.config.EvaluationSettings` through ``registry.metrics``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from omnibench.clips.model import Clip
from omnibench.config import EvaluationSettings
from omnibench.evaluation.detection import DUPLICATE, IGNORED, TP, match_detections
from omnibench.evaluation.detection_rate import assign_bins
from omnibench.evaluation.families import family
from omnibench.evaluation.ground_truth import geometry_at, ground_truth_table, scored_frames
from omnibench.evaluation.matching import MatchRule
from omnibench.evaluation.notes import NO_IDENTITIES, NOT_EXHAUSTIVE, TRACKING_ALL_CLASSES, TRACKING_NOT_EXHAUSTIVE
from omnibench.evaluation.pixel import PixelConfusion
from omnibench.evaluation.results import MethodEvaluation, RunEvaluation, TrackingSummary
from omnibench.evaluation.tracking import TrackingCounts, track_metrics

#: Columns of the per-frame match table (:meth:`JobEvaluation.match_table`).
MATCH_COLUMNS = ("kind", "frame", "gt", "object", "cls", "distance_m", "bin", "det", "track_id",
                 "x", "y", "w", "h", "distance_px", "iou", "status")



@dataclass
class JobEvaluation:
    """Counts and match table of one job; picklable (it travels between processes).

    Parameters
    ----------
    clip_id, detector_label, tracker_label : str, str, str or None
        What was evaluated.
    image_size : tuple of int
        Processing size ``(width, height)``.
    periodic, exhaustive, has_track_ids : bool
        Clip properties that decide which metrics exist.
    fps : float
        Frame rate (for FP per minute).
    frames : tuple of int
        Half-open range of scored frames.
    object_counts : DataFrame
        Per (object, class, bin) instance and detection counts (bootstrap units).
    tp, fp, ignored : int
        Detection outcomes.
    duplicates : int
        Detections left over by the one-to-one assignment on an object that is there
        (fragments, second detections); not false positives of [P]'s rate.
    instances, matches : int
        Non-ignored ground-truth instances of reported classes and those matched.
    centre_error_sum_px, iou_sum : float
        Sums over those matches (localisation).
    pixel : PixelConfusion or None
        Pixel confusion fed by the runner.
    tracking : TrackingCounts or None
        Tracking counts when a tracker ran and identities exist.
    timing : dict of str to ndarray
        Per-stage ms samples after the timing warm-up.
    matches_frame : DataFrame
        The per-frame match table (:data:`MATCH_COLUMNS`).
    notes : list of str
        What was skipped and why.
    """

    clip_id: str
    detector_label: str
    tracker_label: str | None
    image_size: tuple[int, int]
    periodic: bool
    exhaustive: bool
    has_track_ids: bool
    fps: float
    frames: tuple[int, int]
    object_counts: pd.DataFrame
    tp: int
    fp: int
    ignored: int
    instances: int
    matches: int
    centre_error_sum_px: float
    iou_sum: float
    pixel: PixelConfusion | None
    tracking: TrackingCounts | None
    timing: dict[str, np.ndarray]
    matches_frame: pd.DataFrame
    notes: list[str] = field(default_factory=list)
    duplicates: int = 0

    @property
    def method_label(self) -> str:
        """``detector`` or ``detector+tracker``."""
        return self.detector_label if self.tracker_label is None else f"{self.detector_label}+{self.tracker_label}"

    @property
    def scored_frame_count(self) -> int:
        """Number of scored frames."""
        return max(0, self.frames[1] - self.frames[0])

    def match_table(self) -> pd.DataFrame:
        """Per-frame match table: one row per ground-truth instance (``kind='gt'``), detection
        (``'det'``) and live track (``'track'``) of the scored frames; ``status`` is ``tp``,
        ``fp``, ``ignored`` for detections, ``matched``/``missed``/``ignored`` for ground
        truth and ``matched``/``unmatched`` for tracks."""
        return self.matches_frame


def rule_from(settings: EvaluationSettings) -> MatchRule:
    """The matching rule of ``settings``."""
    return MatchRule(settings.matching, settings.iou_threshold, settings.distance_threshold_px)


def evaluate_job(clip: Clip, detections: pd.DataFrame, tracks: pd.DataFrame | None, timings: pd.DataFrame, *,
                 image_size: tuple[int, int], periodic: bool, settings: EvaluationSettings,
                 pixel: PixelConfusion | None, detector_label: str,
                 tracker_label: str | None = None) -> JobEvaluation:
    """Score one job from its record tables.

    Parameters
    ----------
    clip : Clip
        The clip with its ground truth (boxes in ``info.ref_size`` coordinates).
    detections, tracks, timings : DataFrame
        Record tables (``omnibench.records``); ``tracks`` None or empty without a tracker.
    image_size : tuple of int
        ``(width, height)`` of the detector's image; ground truth is scaled to it.
    periodic : bool
        True when x wraps at ``image_size[0]`` (ERP).
    settings : EvaluationSettings
        Matching rule, bins, classes, bootstrap and warm-up settings.
    pixel : PixelConfusion or None
        The pixel confusion the runner accumulated, when label images exist.
    detector_label, tracker_label : str, str or None
        Method labels.

    Returns
    -------
    JobEvaluation
    """
    info = clip.info
    width = float(image_size[0]) if periodic else None
    frames = scored_frames(info, settings.warmup_frames)
    rule = rule_from(settings)
    gt = ground_truth_table(clip, image_size, frames)
    gt_m, det_m = match_detections(gt, detections, rule, width, frames)
    notes: list[str] = []

    counts = family("detection_rate", settings).object_counts(gt_m, info.clip_id)
    localisation = family("localisation", settings).count(gt_m)
    status = det_m["status"].to_numpy()
    if not info.exhaustive:
        notes.append(f"{info.clip_id}: false-positive rate not reported: {NOT_EXHAUSTIVE}")

    tracking = None
    track_rows = pd.DataFrame()
    if tracker_label is not None and tracks is not None:
        if info.has_track_ids:
            tracking = track_metrics(gt, tracks, detections, det_m, rule, width, frames,
                                     geometry=geometry_at(info, image_size), clear_mot=family("clear_mot", settings),
                                     hota=family("hota", settings))
            if not info.exhaustive:
                notes.append(f"{info.clip_id}: tracking: {TRACKING_NOT_EXHAUSTIVE}")
        else:
            notes.append(f"{info.clip_id}: tracking metrics not reported: {NO_IDENTITIES}")
        track_rows = _track_rows(tracks, det_m, frames)

    return JobEvaluation(
        clip_id=info.clip_id, detector_label=detector_label, tracker_label=tracker_label,
        image_size=(int(image_size[0]), int(image_size[1])), periodic=periodic, exhaustive=info.exhaustive,
        has_track_ids=info.has_track_ids, fps=float(info.fps), frames=frames, object_counts=counts,
        tp=int((status == TP).sum()), fp=int((status == "fp").sum()), ignored=int((status == IGNORED).sum()),
        duplicates=int((status == DUPLICATE).sum()),
        instances=localisation.instances, matches=localisation.matches,
        centre_error_sum_px=localisation.centre_error_sum_px, iou_sum=localisation.iou_sum,
        pixel=pixel, tracking=tracking, timing=family("timing", settings).samples(timings),
        matches_frame=_match_table(gt_m, det_m, track_rows, settings), notes=notes,
    )


def _track_rows(tracks: pd.DataFrame, det_m: pd.DataFrame, frames: tuple[int, int]) -> pd.DataFrame:
    t = tracks[(tracks["frame"] >= frames[0]) & (tracks["frame"] < frames[1])]
    joined = t.merge(det_m[["frame", "det", "gt", "object", "status"]], on=["frame", "det"], how="left")
    matched = joined["status"].eq(TP).fillna(False).to_numpy(bool)
    return pd.DataFrame({
        "kind": "track", "frame": joined["frame"].to_numpy(np.int64),
        "gt": np.where(matched, joined["gt"].fillna(-1), -1).astype(np.int64),
        "object": np.where(matched, joined["object"].fillna(-1), -1).astype(np.int64),
        "det": joined["det"].to_numpy(np.int64), "track_id": joined["track_id"].to_numpy(np.int64),
        "x": joined["est_x"].to_numpy(float), "y": joined["est_y"].to_numpy(float),
        "status": np.where(matched, "matched", "unmatched"),
    })


def _match_table(gt_m: pd.DataFrame, det_m: pd.DataFrame, track_rows: pd.DataFrame,
                 settings: EvaluationSettings) -> pd.DataFrame:
    gt_status = np.where(gt_m["ignore"], "ignored", np.where(gt_m["det"] >= 0, "matched", "missed"))
    g = pd.DataFrame({
        "kind": "gt", "frame": gt_m["frame"], "gt": gt_m["gt"], "object": gt_m["object"], "cls": gt_m["cls"],
        "distance_m": gt_m["distance_m"], "bin": assign_bins(gt_m["distance_m"].to_numpy(float),
                                                             settings.distance_bins_m),
        "det": gt_m["det"], "track_id": gt_m["track_id"], "x": gt_m["x"], "y": gt_m["y"], "w": gt_m["w"],
        "h": gt_m["h"], "distance_px": gt_m["distance_px"], "iou": gt_m["iou"], "status": gt_status,
    })
    d = pd.DataFrame({
        "kind": "det", "frame": det_m["frame"].astype(np.int64), "gt": det_m["gt"], "object": det_m["object"],
        "det": det_m["det"].astype(np.int64), "x": det_m["x"].astype(float), "y": det_m["y"].astype(float),
        "w": det_m["w"].astype(float), "h": det_m["h"].astype(float), "status": det_m["status"].astype(str),
    })
    parts = [p for p in (g, d, track_rows) if not p.empty]
    table = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=list(MATCH_COLUMNS))
    table = table.reindex(columns=list(MATCH_COLUMNS))
    types = {"kind": "string", "frame": "int64", "gt": "Int64", "object": "Int64", "cls": "string",
             "distance_m": "float64", "bin": "string", "det": "Int64", "track_id": "Int64", "x": "float64",
             "y": "float64", "w": "float64", "h": "float64", "distance_px": "float64", "iou": "float64",
             "status": "string"}
    return table.astype(types).sort_values(["frame", "kind"], kind="stable").reset_index(drop=True)


def combine(jobs: Sequence[JobEvaluation], settings: EvaluationSettings) -> RunEvaluation:
    """Pool jobs per method label by summing counts and pooling objects (module docstring).

    Every section comes from the registered metric family of that name
    (:mod:`omnibench.evaluation.families`), built from ``settings``.
    """
    by_label: dict[str, list[JobEvaluation]] = {}
    for job in jobs:
        by_label.setdefault(job.method_label, []).append(job)
    methods = {label: _combine_method(label, group, settings) for label, group in by_label.items()}
    return RunEvaluation(methods=methods, settings=settings.model_dump(mode="json"))


def _combine_method(label: str, jobs: list[JobEvaluation], settings: EvaluationSettings) -> MethodEvaluation:
    notes = [n for j in jobs for n in j.notes]
    tracking = _tracking(jobs, settings)
    if tracking is not None:
        notes.append(TRACKING_ALL_CLASSES)
    return MethodEvaluation(
        label=label, detector=jobs[0].detector_label, tracker=jobs[0].tracker_label,
        clips=[j.clip_id for j in jobs], detection_rate=family("detection_rate", settings).summarise(jobs),
        false_positives=family("false_positives", settings).summarise(jobs),
        localisation=family("localisation", settings).summarise(jobs),
        pixel=family("cdnet_pixel", settings).summarise(jobs), tracking=tracking,
        timing=family("timing", settings).summarise(jobs), notes=notes)


def _tracking(jobs: list[JobEvaluation], settings: EvaluationSettings) -> TrackingSummary | None:
    if jobs[0].tracker_label is None:
        return None
    skipped = [j.clip_id for j in jobs if j.tracking is None]
    if len(skipped) == len(jobs):
        return None
    clear = family("clear_mot", settings).summarise(jobs)
    clear.update(family("identity", settings).summarise(jobs))
    return TrackingSummary(
        **family("paper_tracking", settings).summarise(jobs), clear=clear, hota=family("hota", settings).summarise(jobs),
        skipped_clips=skipped, note=f"skipped {', '.join(skipped)}: {NO_IDENTITIES}" if skipped else "")
