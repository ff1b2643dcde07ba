"""The evaluation entry points the runner calls (``docs/metrics.md``; ``docs/internals.md``).

* :func:`evaluate_job` scores one job (a clip through one detector, optionally one
  tracker) from its record tables and returns a picklable :class:`JobEvaluation` that
  keeps *counts* (per-object detection counts, TP/FP, pixel confusion, CLEAR and HOTA
  counts, raw stage times) and the per-frame match table;
* :func:`combine` pools the jobs of a run per method label, by summing counts and
  pooling objects (never by averaging rates, as TrackEval combines sequences), and
  returns the typed :class:`~omnibench.evaluation.results.RunEvaluation` that is saved as
  ``metrics.json`` (schema: ``docs/metrics.md``).

Both loop over the registered metric families (contract: :mod:`omnibench.evaluation.family`),
built from the run's :class:`~omnibench.evaluation.settings.EvaluationSettings`: a job
keeps each family's counts under its section, and each method's ``metrics.json`` section
is that family's combination of them.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from omnibench.clips.model import Clip
from omnibench.evaluation.detection import TP, match_detections
from omnibench.evaluation.detection_rate import assign_bins
from omnibench.evaluation.family import JobInput, MetricFamily, build
from omnibench.evaluation.ground_truth import ground_truth_table, grow_boxes, scored_frames
from omnibench.evaluation.matching import MatchRule
from omnibench.evaluation.pixel import PixelConfusion
from omnibench.evaluation.results import MethodEvaluation, RunEvaluation
from omnibench.evaluation.settings import EvaluationSettings
from omnibench.evaluation.short_clips import short_clip_notes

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
        Frame rate.
    frames : tuple of int
        Half-open range of scored frames.
    counts : dict
        Each metric family's counts of the job, under the family's section.
    matches_frame : DataFrame
        The per-frame match table (:data:`MATCH_COLUMNS`).
    notes : list of str
        What was skipped and why, after the clip reader's warnings (``Clip.warnings``).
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
    counts: dict[str, Any]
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
                 tracker_label: str | None = None, detector: str | None = None,
                 detector_params: Mapping[str, Any] | None = None, with_match_table: bool = True,
                 sections: Collection[str] | None = None) -> JobEvaluation:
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
    detector, detector_params : str and mapping, optional
        Registered name and parameters of the detector, for the note on an initialisation
        longer than the clip (:mod:`omnibench.evaluation.short_clips`).
    with_match_table : bool
        Keep the per-frame match table (the runner stores it for the report); False leaves it empty (the columns
        of :data:`MATCH_COLUMNS`, no row), which saves its memory when only the metrics are wanted
        (``omnibench evaluate``). The counts are the same either way.
    sections : collection of str, optional
        Compute only the metric families of these sections (``omnibench evaluate --metrics``); default every
        registered family. A family's numbers do not depend on which others are computed.

    Returns
    -------
    JobEvaluation
    """
    info = clip.info
    width = float(image_size[0]) if periodic else None
    frames = scored_frames(info, settings.warmup_frames)
    rule = rule_from(settings)
    gt = grow_boxes(ground_truth_table(clip, image_size, frames), settings.gt_margin_px, image_size, periodic)
    gt_m, det_m = match_detections(gt, detections, rule, width, frames)
    scored_tracks = tracks if tracker_label is not None else None  # a detector alone has no tracks to score
    job = JobInput(clip=clip, gt=gt, gt_matches=gt_m, det_matches=det_m, detections=detections,
                   tracks=scored_tracks, timings=timings, pixel=pixel, rule=rule, width=width,
                   frames=frames, image_size=(int(image_size[0]), int(image_size[1])),
                   tracker_label=tracker_label, notes=[f"{info.clip_id}: {w}" for w in clip.warnings])
    processed = int(timings["frame"].nunique()) if not timings.empty else info.num_frames
    job.notes.extend(short_clip_notes(info.clip_id, processed, detector=detector, detector_label=detector_label,
                                      detector_params=detector_params, warmup_frames=settings.warmup_frames,
                                      timing_warmup_frames=settings.timing_warmup_frames if not timings.empty else 0))
    counts = {fam.section: fam.compute(job) for fam in build(settings, sections)}
    if with_match_table:
        track_rows = _track_rows(scored_tracks, det_m, frames) if scored_tracks is not None else pd.DataFrame()
        table = _match_table(gt_m, det_m, track_rows, settings)
    else:
        table = _match_table(gt_m.iloc[:0], det_m.iloc[:0], pd.DataFrame(), settings)
    return JobEvaluation(
        clip_id=info.clip_id, detector_label=detector_label, tracker_label=tracker_label, image_size=job.image_size,
        periodic=periodic, exhaustive=info.exhaustive, has_track_ids=info.has_track_ids, fps=float(info.fps),
        frames=frames, counts=counts, matches_frame=table, notes=job.notes)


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


def combine(jobs: Sequence[JobEvaluation], settings: EvaluationSettings,
            by_clip_sections: Collection[str] | None = None,
            step: Callable[[str], None] | None = None,
            by_clip: Callable[[], Mapping[str, dict[str, MethodEvaluation]]] | None = None,
            sections: Collection[str] | None = None,
            methods: Callable[[], Mapping[str, MethodEvaluation]] | None = None) -> RunEvaluation:
    """Pool jobs per method label by summing counts and pooling objects (module docstring).

    Every section comes from the registered metric family that declares it, built from ``settings``.
    With more than one clip, each clip is also combined on its own (``RunEvaluation.by_clip``), with
    every section, or only those of ``by_clip_sections`` when given (a reading of [P] needs per clip
    only what its claims read, ``omnibench.paper.quantities.BY_CLIP_SECTIONS``).
    The claims of [P] are decided on the result by :func:`omnibench.paper.engine.decide` (above evaluation).
    ``step`` is called with a few words as each method of the run, then each clip, is combined (progress lines).
    ``by_clip``, when given, is called after the run's methods are combined and returns the clip-by-clip part,
    each clip's :func:`combine_clip` of the same jobs and settings made elsewhere (the runner has them made on its
    executor, a detector's labels at a time); it is used only when the jobs come from more than one clip, and each
    clip's methods are taken in the order of its jobs' labels.
    ``sections``, when given, combines only those families (the jobs must have been evaluated with at least them).
    ``methods``, when given, is called instead of combining the run's methods here and returns them, each label's
    :func:`combine_methods` of the same jobs and settings made elsewhere (the runner has them made on its executor,
    a detector's labels together); they are taken in the order of the jobs' labels.
    """
    say = step if step is not None else (lambda what: None)
    if methods is not None:
        made_methods = methods()
        run_methods = {label: made_methods[label] for label in dict.fromkeys(j.method_label for j in jobs)}
    else:
        run_methods = _combine_methods(jobs, build(settings, sections),
                                       lambda label, k, n: say(f"method {label} ({k}/{n})"))
    return _with_clips(jobs, settings, run_methods, by_clip_sections, say, by_clip, sections)


def combine_methods(jobs: Sequence[JobEvaluation], settings: EvaluationSettings) -> dict[str, MethodEvaluation]:
    """The run-wide part of :func:`combine` for the labels of ``jobs``: each label's jobs pooled over all their clips
    (every section), ``method label -> MethodEvaluation`` in the order of the jobs' labels. Made on the executor for
    a detector's labels at a time, it gives the methods the runner's process gives (a label's jobs keep their order)."""
    return _combine_methods(jobs, build(settings))


def _with_clips(jobs: Sequence[JobEvaluation], settings: EvaluationSettings, methods: dict[str, MethodEvaluation],
                by_clip_sections: Collection[str] | None, say: Callable[[str], None],
                by_clip: Callable[[], Mapping[str, dict[str, MethodEvaluation]]] | None,
                sections: Collection[str] | None) -> RunEvaluation:
    """:func:`combine` from the run's ``methods``: the clip-by-clip part added (made here, or by ``by_clip``)."""
    clips = list(dict.fromkeys(j.clip_id for j in jobs))
    if len(clips) < 2:
        return RunEvaluation(methods=methods, settings=settings, by_clip={})
    if by_clip is not None:
        made = by_clip()
        return RunEvaluation(methods=methods, settings=settings, by_clip={
            clip: {label: made[clip][label] for label in dict.fromkeys(j.method_label for j in jobs if j.clip_id == clip)}
            for clip in clips})
    clip_sections = by_clip_sections if sections is None else [
        s for s in sections if by_clip_sections is None or s in by_clip_sections]
    per_clip: dict[str, dict[str, MethodEvaluation]] = {}
    for k, clip in enumerate(clips, 1):
        say(f"clip {clip} ({k}/{len(clips)})")
        per_clip[clip] = combine_clip(jobs, settings, clip, clip_sections)
    return RunEvaluation(methods=methods, settings=settings, by_clip=per_clip)


def combine_clip(jobs: Sequence[JobEvaluation], settings: EvaluationSettings, clip_id: str,
                 by_clip_sections: Collection[str] | None = None) -> dict[str, MethodEvaluation]:
    """The methods of one clip of :func:`combine`'s clip-by-clip part: the jobs of ``clip_id`` combined on their own
    (every section, or those of ``by_clip_sections``)."""
    families = build(settings)
    per_clip = families if by_clip_sections is None else [f for f in families if f.section in by_clip_sections]
    return _combine_methods([j for j in jobs if j.clip_id == clip_id], per_clip)


def _combine_methods(jobs: Sequence[JobEvaluation], families: list[MetricFamily[Any]],
                     step: Callable[[str, int, int], None] | None = None) -> dict[str, MethodEvaluation]:
    by_label: dict[str, list[JobEvaluation]] = {}
    for job in jobs:
        by_label.setdefault(job.method_label, []).append(job)
    methods = {}
    for k, (label, group) in enumerate(by_label.items(), 1):
        if step is not None:
            step(label, k, len(by_label))
        sections = {fam.section: fam.combine(group) for fam in families}
        notes = [n for j in group for n in j.notes]
        notes += [n for fam in families for n in fam.method_notes(sections[fam.section])]
        methods[label] = MethodEvaluation(label=label, detector=group[0].detector_label,
                                          tracker=group[0].tracker_label, clips=[j.clip_id for j in group],
                                          sections=sections, notes=notes)
    return methods
