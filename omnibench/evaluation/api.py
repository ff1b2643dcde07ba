"""The evaluation entry points the runner calls (spec ``algorithms.md`` §7; issue 8).

* :func:`evaluate_job` scores one job (a clip through one detector, optionally one
  tracker) from its record tables and returns a picklable :class:`JobEvaluation` that
  keeps *counts* (per-object detection counts, TP/FP, pixel confusion, CLEAR and HOTA
  counts, raw stage times) and the per-frame match table;
* :func:`combine` pools the jobs of a run per method label, by summing counts and
  pooling objects (never by averaging rates, as TrackEval combines sequences), and
  returns the typed :class:`~omnibench.evaluation.results.RunEvaluation` that is saved as
  ``metrics.json`` (schema: ``docs/metrics.md``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from omnibench.clips.model import Clip
from omnibench.config import EvaluationSettings
from omnibench.evaluation import clear as clear_mod
from omnibench.evaluation import hota as hota_mod
from omnibench.evaluation import timing as timing_mod
from omnibench.evaluation.detection import IGNORED, TP, match_detections
from omnibench.evaluation.detection_rate import assign_bins, detection_rates, object_counts
from omnibench.evaluation.ground_truth import geometry_at, ground_truth_table, scored_frames
from omnibench.evaluation.matching import MatchRule
from omnibench.evaluation.pixel import PixelConfusion, average_metrics
from omnibench.evaluation.results import (
    FalsePositiveSummary,
    LocalisationSummary,
    MethodEvaluation,
    PixelSummary,
    RunEvaluation,
    TimingSummary,
    TrackingSummary,
)
from omnibench.evaluation.tracking import TrackingCounts, track_metrics

#: Columns of the per-frame match table (:meth:`JobEvaluation.match_table`).
MATCH_COLUMNS = ("kind", "frame", "gt", "object", "cls", "distance_m", "bin", "det", "track_id",
                 "x", "y", "w", "h", "distance_px", "iou", "status")

NOT_EXHAUSTIVE = ("annotation is not exhaustive (not every mover is labelled), so unmatched detections "
                  "cannot be called false positives")
NO_IDENTITIES = "ground truth has no track identities, so tracking metrics are undefined"
TRACKING_NOT_EXHAUSTIVE = ("annotation is not exhaustive: CLEAR FP and MOTA, IDF1, HOTA count tracks on unlabelled "
                           "movers as false, read them as lower bounds")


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

    counts = object_counts(gt_m, edges=settings.distance_bins_m, classes=settings.classes,
                           group_rule=settings.group_rule, object_prefix=info.clip_id)
    reported = gt_m[~gt_m["ignore"] & gt_m["cls"].isin(list(settings.classes))]
    matched = reported[reported["det"] >= 0]
    status = det_m["status"].to_numpy()
    if not info.exhaustive:
        notes.append(f"{info.clip_id}: false-positive rate not reported: {NOT_EXHAUSTIVE}")

    tracking = None
    track_rows = pd.DataFrame()
    if tracker_label is not None and tracks is not None:
        if info.has_track_ids:
            tracking = track_metrics(gt, tracks, detections, det_m, rule, width, frames,
                                     geometry=geometry_at(info, image_size))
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
        instances=len(reported), matches=len(matched),
        centre_error_sum_px=float(matched["distance_px"].sum()), iou_sum=float(matched["iou"].sum()),
        pixel=pixel, tracking=tracking,
        timing=timing_mod.stage_samples(timings, settings.timing_warmup_frames),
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
    """Pool jobs per method label by summing counts and pooling objects (module docstring)."""
    by_label: dict[str, list[JobEvaluation]] = {}
    for job in jobs:
        by_label.setdefault(job.method_label, []).append(job)
    methods = {label: _combine_method(label, group, settings) for label, group in by_label.items()}
    return RunEvaluation(methods=methods, settings=settings.model_dump(mode="json"))


def _combine_method(label: str, jobs: list[JobEvaluation], settings: EvaluationSettings) -> MethodEvaluation:
    notes = [n for j in jobs for n in j.notes]
    counts = pd.concat([j.object_counts for j in jobs], ignore_index=True)
    rates = detection_rates(counts, edges=settings.distance_bins_m, classes=settings.classes,
                            object_fraction=settings.object_fraction, resamples=settings.bootstrap,
                            confidence=settings.confidence, seed=settings.seed)
    instances = sum(j.instances for j in jobs)
    matches = sum(j.matches for j in jobs)
    localisation = LocalisationSummary(
        instances=instances, matches=matches, recall=_ratio(matches, instances),
        mean_centre_error_px=_ratio(sum(j.centre_error_sum_px for j in jobs), matches),
        mean_iou=_ratio(sum(j.iou_sum for j in jobs), matches))
    timing = TimingSummary(stages=timing_mod.summarise(timing_mod.pool(j.timing for j in jobs)),
                           image_sizes=sorted([list(s) for s in {j.image_size for j in jobs}]),
                           cpu=timing_mod.cpu_model(), warmup_frames=settings.timing_warmup_frames)
    return MethodEvaluation(
        label=label, detector=jobs[0].detector_label, tracker=jobs[0].tracker_label,
        clips=[j.clip_id for j in jobs], detection_rate=rates, false_positives=_false_positives(jobs),
        localisation=localisation, pixel=_pixel(jobs), tracking=_tracking(jobs), timing=timing, notes=notes)


def _false_positives(jobs: list[JobEvaluation]) -> FalsePositiveSummary | None:
    exhaustive = [j for j in jobs if j.exhaustive]
    skipped = [j.clip_id for j in jobs if not j.exhaustive]
    note = f"skipped {', '.join(skipped)}: {NOT_EXHAUSTIVE}" if skipped else ""
    if not exhaustive:
        return None
    tp = sum(j.tp for j in exhaustive)
    fp = sum(j.fp for j in exhaustive)
    frames = sum(j.scored_frame_count for j in exhaustive)
    minutes = sum(j.scored_frame_count / j.fps / 60.0 for j in exhaustive if j.fps > 0)
    return FalsePositiveSummary(tp=tp, fp=fp, ignored=sum(j.ignored for j in exhaustive), frames=frames,
                                minutes=minutes, fp_rate=_ratio(fp, tp + fp), fp_per_frame=_ratio(fp, frames),
                                fp_per_minute=_ratio(fp, minutes), skipped_clips=skipped, note=note)


def _pixel(jobs: list[JobEvaluation]) -> PixelSummary | None:
    with_pixels = [j for j in jobs if j.pixel is not None and j.pixel.frames > 0]
    if not with_pixels:
        return None
    total = PixelConfusion()
    for j in with_pixels:
        total = total + j.pixel
    per_clip = {j.clip_id: j.pixel.metrics() for j in with_pixels}
    return PixelSummary(confusion=total, per_clip=per_clip, mean=average_metrics(per_clip.values()))


def _tracking(jobs: list[JobEvaluation]) -> TrackingSummary | None:
    if jobs[0].tracker_label is None:
        return None
    tracked = [j.tracking for j in jobs if j.tracking is not None]
    skipped = [j.clip_id for j in jobs if j.tracking is None]
    if not tracked:
        return None
    s = {k: sum(getattr(t, k) for t in tracked) for k in (
        "innovation_sum_px", "innovation_pairs", "wrong_associations", "associations",
        "position_sum_px", "position_pairs", "position_sum_m", "position_pairs_m")}
    return TrackingSummary(
        innovation_px=_ratio(s["innovation_sum_px"], s["innovation_pairs"]), innovation_pairs=s["innovation_pairs"],
        matching_error_rate=_ratio(s["wrong_associations"], s["associations"]),
        wrong_associations=s["wrong_associations"], associations=s["associations"],
        position_error_px=_ratio(s["position_sum_px"], s["position_pairs"]),
        position_error_m=_ratio(s["position_sum_m"], s["position_pairs_m"]),
        position_pairs=s["position_pairs"], position_pairs_m=s["position_pairs_m"],
        clear=clear_mod.combine(t.clear for t in tracked).summary(),
        hota=hota_mod.combine(t.hota for t in tracked).summary(),
        skipped_clips=skipped, note=f"skipped {', '.join(skipped)}: {NO_IDENTITIES}" if skipped else "")


def _ratio(a: float, b: float) -> float:
    return float(a) / float(b) if b else math.nan
