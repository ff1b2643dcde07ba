"""The metric families of ``registry.metrics`` (issue 2 registry; spec ``algorithms.md`` §7).

Each family is a registered component: its constructor takes the
:class:`~omnibench.config.EvaluationSettings` fields it uses (same names, types and
defaults), so ``omnibench list metrics`` shows what every number depends on.
:func:`family` builds a family from a run's settings through the registry, and
:func:`~omnibench.evaluation.api.evaluate_job` and :func:`~omnibench.evaluation.api.combine`
call the families' methods: ``summarise(jobs)`` turns the per-job counts of one method
label into its section of ``metrics.json`` (summing counts or pooling units, never
averaging rates), and the per-job methods (``object_counts``, ``count``, ``samples``,
``distances``, ``similarity``) produce those counts.

Families: ``detection_rate``, ``false_positives``, ``localisation``, ``cdnet_pixel``,
``paper_tracking``, ``clear_mot``, ``identity``, ``hota``, ``timing``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Annotated, Any, Literal, NamedTuple

import numpy as np
import pandas as pd
from pydantic import Field

from omnibench import registry
from omnibench.errors import OmnibenchError
from omnibench.evaluation import clear as clear_mod
from omnibench.evaluation import hota as hota_mod
from omnibench.evaluation import timing as timing_mod
from omnibench.evaluation.bootstrap import cell_rng, ratio_interval
from omnibench.evaluation.detection import DUPLICATE, FP, TP
from omnibench.evaluation.detection_rate import DetectionRateCell, detection_rates, object_counts
from omnibench.evaluation.matching import PairScores
from omnibench.evaluation.notes import NOT_EXHAUSTIVE
from omnibench.evaluation.pixel import PixelConfusion, average_metrics
from omnibench.evaluation.results import FalsePositiveSummary, LocalisationSummary, PixelSummary, TimingSummary

if TYPE_CHECKING:
    from omnibench.config import EvaluationSettings
    from omnibench.evaluation.api import JobEvaluation

MatchingName = Literal["centre_in_box", "centre_distance", "iou"]
ClassName = Literal["vehicle", "pedestrian", "cyclist", "wheelchair", "other"]
Fraction = Annotated[float, Field(gt=0, le=1)]
Confidence = Annotated[float, Field(gt=0, lt=1)]
Resamples = Annotated[int, Field(ge=0)]
FrameCount = Annotated[int, Field(ge=0)]
DistanceThreshold = Annotated[float, Field(gt=0)] | None

DEFAULT_BINS_M = (0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0)
DEFAULT_CLASSES = ("vehicle", "pedestrian", "cyclist", "wheelchair")

#: Every family, in the order of the ``metrics.json`` sections.
FAMILIES = ("detection_rate", "false_positives", "localisation", "cdnet_pixel", "paper_tracking", "clear_mot",
            "identity", "hota", "timing")

#: Keys of the ``tracking.clear`` mapping that come from the identity family.
IDENTITY_KEYS = ("idf1", "idp", "idr", "idtp", "idfp", "idfn")


def family(name: str, settings: EvaluationSettings) -> Any:
    """The family ``name`` built through the registry with its parameters taken from ``settings``."""
    info = registry.metrics.get(name, where="metrics")
    params = {p.name: getattr(settings, p.name) for p in info.params}
    return registry.metrics.create(name, params, where=f"evaluation ({name})")


def _ratio(a: float, b: float) -> float:
    return float(a) / float(b) if b else float("nan")


@registry.metrics.register("detection_rate")
class DetectionRate:
    """Detection rate per class x ground-distance bin, frame- and object-level, bootstrap CIs (spec §7.1, [P] Fig. 16).

    RECON definitions (register items 11 and 12; :mod:`omnibench.evaluation.detection_rate`):
    frame level = detected ground-truth instances / instances, object level = objects
    detected in at least ``object_fraction`` of their frames in the bin / objects; the
    intervals resample objects (their frames are correlated), pooled over the clips of a
    method label.

    Parameters
    ----------
    distance_bins_m : sequence of float
        Edges of the ground-distance bins, metres (increasing, >= 0).
    classes : sequence of str
        Reported classes (``all`` pools them).
    object_fraction : float
        Object-level detection: detected in at least this fraction of its frames in a bin.
    group_rule : bool
        [P] Sec. V-A: one detection may satisfy all members of a walking group.
    bootstrap : int
        Resamples over objects (0 = no interval).
    confidence : float
        Confidence level of the intervals.
    seed : int
        Seed of the bootstrap (combined with each cell's name).
    """

    def __init__(self, *, distance_bins_m: Sequence[float] = DEFAULT_BINS_M,
                 classes: Sequence[ClassName] = DEFAULT_CLASSES, object_fraction: Fraction = 0.5,
                 group_rule: bool = True, bootstrap: Resamples = 1000, confidence: Confidence = 0.95,
                 seed: int = 0) -> None:
        edges = [float(e) for e in distance_bins_m]
        if len(edges) < 2 or edges[0] < 0 or any(b <= a for a, b in zip(edges, edges[1:], strict=False)):
            raise OmnibenchError("distance_bins_m", "distance bin edges must be >= 0, at least two, strictly increasing")
        self.distance_bins_m = edges
        self.classes = list(classes)
        self.object_fraction = object_fraction
        self.group_rule = group_rule
        self.bootstrap = bootstrap
        self.confidence = confidence
        self.seed = seed

    def object_counts(self, gt_matches: pd.DataFrame, clip_id: str) -> pd.DataFrame:
        """Per (object, class, bin) instance and detection counts of one job (the bootstrap units)."""
        return object_counts(gt_matches, edges=self.distance_bins_m, classes=self.classes,
                             group_rule=self.group_rule, object_prefix=clip_id)

    def summarise(self, jobs: Sequence[JobEvaluation]) -> dict[str, dict[str, DetectionRateCell]]:
        """``class -> bin -> DetectionRateCell`` of the objects of all ``jobs`` pooled."""
        counts = pd.concat([j.object_counts for j in jobs], ignore_index=True)
        return detection_rates(counts, edges=self.distance_bins_m, classes=self.classes,
                               object_fraction=self.object_fraction, resamples=self.bootstrap,
                               confidence=self.confidence, seed=self.seed)


@registry.metrics.register("false_positives")
class FalsePositives:
    """False-positive rate FP / (TP + FP) with a bootstrap CI over frames, FP per frame and per minute (spec §7.1).

    [P] Table 1's "false positive rate" with the RECON denominator ``TP + FP``, where a
    true positive is any detection on an annotated object (duplicates of a matched object
    included; the strict one-to-one rate is reported beside it as ``fp_rate_one_to_one``). Only
    exhaustively annotated clips count (elsewhere an unmatched detection may be an
    unlabelled mover). The interval is a percentile bootstrap that resamples the scored
    *frames* of those clips, each carrying its FP and TP + FP counts, because the
    detections of one frame are correlated (one background flicker gives several);
    seeded by ``seed`` and the name ``false_positives|fp_rate``.

    Parameters
    ----------
    bootstrap : int
        Resamples over frames (0 = no interval).
    confidence : float
        Confidence level of the interval.
    seed : int
        Seed of the bootstrap.
    """

    #: Name mixed into the bootstrap seed.
    CELL = "false_positives|fp_rate"

    def __init__(self, *, bootstrap: Resamples = 1000, confidence: Confidence = 0.95, seed: int = 0) -> None:
        self.bootstrap = bootstrap
        self.confidence = confidence
        self.seed = seed

    @staticmethod
    def frame_counts(job: JobEvaluation) -> tuple[np.ndarray, np.ndarray]:
        """Per scored frame of ``job``: its detections on an object (matched or duplicate) and its false positives."""
        first, stop = job.frames
        n = max(0, stop - first)
        table = job.match_table()
        dets = table[table["kind"] == "det"]
        frame = dets["frame"].to_numpy(np.int64) - first
        status = dets["status"].to_numpy(str)
        tp = np.bincount(frame[(status == TP) | (status == DUPLICATE)], minlength=n)[:n]
        fp = np.bincount(frame[status == FP], minlength=n)[:n]
        return tp.astype(np.int64), fp.astype(np.int64)

    def summarise(self, jobs: Sequence[JobEvaluation]) -> FalsePositiveSummary | None:
        """The summary over the exhaustive clips of ``jobs``; None when there is none."""
        exhaustive = [j for j in jobs if j.exhaustive]
        skipped = [j.clip_id for j in jobs if not j.exhaustive]
        if not exhaustive:
            return None
        per_frame = [self.frame_counts(j) for j in exhaustive]
        tp_frames = np.concatenate([tp for tp, _ in per_frame])
        fp_frames = np.concatenate([fp for _, fp in per_frame])
        low, high = ratio_interval(fp_frames, tp_frames + fp_frames, resamples=self.bootstrap,
                                   confidence=self.confidence, rng=cell_rng(self.seed, self.CELL))
        tp = sum(j.tp for j in exhaustive)
        fp = sum(j.fp for j in exhaustive)
        dup = sum(getattr(j, "duplicates", 0) for j in exhaustive)
        frames = sum(j.scored_frame_count for j in exhaustive)
        minutes = sum(j.scored_frame_count / j.fps / 60.0 for j in exhaustive if j.fps > 0)
        return FalsePositiveSummary(
            tp=tp, fp=fp, ignored=sum(j.ignored for j in exhaustive), frames=frames, minutes=minutes,
            fp_rate=_ratio(fp, tp + dup + fp), fp_per_frame=_ratio(fp, frames), fp_per_minute=_ratio(fp, minutes),
            skipped_clips=skipped, note=f"skipped {', '.join(skipped)}: {NOT_EXHAUSTIVE}" if skipped else "",
            fp_rate_low=low, fp_rate_high=high, duplicates=dup, fp_rate_one_to_one=_ratio(fp + dup, tp + dup + fp))


class LocalisationCounts(NamedTuple):
    """Per-job localisation counts: instances, matches and the sums behind the means."""

    instances: int
    matches: int
    centre_error_sum_px: float
    iou_sum: float


@registry.metrics.register("localisation")
class Localisation:
    """Recall, mean centre error (px) and mean IoU of one-to-one matches, every clip (spec §7.1 matching).

    Counted over the non-ignored ground truth of the reported classes, all distances,
    without the group rule; reported for clips that are not exhaustive too (recall
    does not need every mover labelled).

    Parameters
    ----------
    classes : sequence of str
        Reported classes.
    """

    def __init__(self, *, classes: Sequence[ClassName] = DEFAULT_CLASSES) -> None:
        self.classes = list(classes)

    def count(self, gt_matches: pd.DataFrame) -> LocalisationCounts:
        """Instances, matches and distance / IoU sums of one job's ground-truth match table."""
        reported = gt_matches[~gt_matches["ignore"] & gt_matches["cls"].isin(self.classes)]
        matched = reported[reported["det"] >= 0]
        return LocalisationCounts(len(reported), len(matched), float(matched["distance_px"].sum()),
                                  float(matched["iou"].sum()))

    def summarise(self, jobs: Sequence[JobEvaluation]) -> LocalisationSummary:
        """Counts summed over ``jobs``, then the ratios."""
        instances = sum(j.instances for j in jobs)
        matches = sum(j.matches for j in jobs)
        return LocalisationSummary(
            instances=instances, matches=matches, recall=_ratio(matches, instances),
            mean_centre_error_px=_ratio(sum(j.centre_error_sum_px for j in jobs), matches),
            mean_iou=_ratio(sum(j.iou_sum for j in jobs), matches))


@registry.metrics.register("cdnet_pixel")
class CdnetPixel:
    """CDnet per-pixel Recall, Specificity, FPR, FNR, PWC, Precision, F-measure as the official scripts (spec §7.2).

    The per-frame confusion (:class:`~omnibench.evaluation.pixel.PixelConfusion`: 170,
    85 and pixels outside the ROI not counted, 50 negative and a shadow error) is
    accumulated over the scored frames of each clip with label images; the metrics are
    computed per clip from its summed confusion and averaged over clips, as CDnet does.
    It has no settings of its own.
    """

    def summarise(self, jobs: Sequence[JobEvaluation]) -> PixelSummary | None:
        """Summed confusion, per-clip metrics and their CDnet mean; None without label images."""
        with_pixels = [j for j in jobs if j.pixel is not None and j.pixel.frames > 0]
        if not with_pixels:
            return None
        total = PixelConfusion()
        for j in with_pixels:
            total = total + j.pixel
        per_clip = {j.clip_id: j.pixel.metrics() for j in with_pixels}
        return PixelSummary(confusion=total, per_clip=per_clip, mean=average_metrics(per_clip.values()))


@registry.metrics.register("paper_tracking")
class PaperTracking:
    """[P]'s tracking figures: mean |p_pred - p_det| (px), matching error rate, position error (spec §7.1, RECON).

    ``innovation_px`` is the mean innovation over (track, detection) associations with a
    prediction (the paper's 1.67 px); ``matching_error_rate`` the associations whose
    detection belongs to another ground-truth object than the track's majority object,
    over associations whose detection matched ground truth (the paper's 1.8 %);
    ``position_error_px`` / ``_m`` the mean distance of ``p_est`` to the matched
    ground-truth centre (metres on the ground plane where the camera is calibrated).
    Counts come from :func:`omnibench.evaluation.tracking.track_metrics`; it has no
    settings of its own (matching follows ``evaluation.matching``).
    """

    def summarise(self, jobs: Sequence[JobEvaluation]) -> dict[str, float | int]:
        """The paper's figures and the position errors from the summed tracking counts of ``jobs``."""
        tracked = [j.tracking for j in jobs if j.tracking is not None]
        s = {k: sum(getattr(t, k) for t in tracked) for k in (
            "innovation_sum_px", "innovation_pairs", "wrong_associations", "associations",
            "position_sum_px", "position_pairs", "position_sum_m", "position_pairs_m")}
        return {
            "innovation_px": _ratio(s["innovation_sum_px"], s["innovation_pairs"]),
            "innovation_pairs": s["innovation_pairs"],
            "matching_error_rate": _ratio(s["wrong_associations"], s["associations"]),
            "wrong_associations": s["wrong_associations"], "associations": s["associations"],
            "position_error_px": _ratio(s["position_sum_px"], s["position_pairs"]),
            "position_error_m": _ratio(s["position_sum_m"], s["position_pairs_m"]),
            "position_pairs": s["position_pairs"], "position_pairs_m": s["position_pairs_m"],
        }


def _clear_counts(jobs: Sequence[JobEvaluation]) -> dict[str, Any]:
    tracked = [j.tracking.clear for j in jobs if j.tracking is not None]
    return clear_mod.combine(tracked).summary()


@registry.metrics.register("clear_mot")
class ClearMot:
    """CLEAR-MOT: MOTA, MOTP, FP, FN, IDSW, Frag, MT/PT/ML with motmetrics 1.4.0's event rules (spec §7.3).

    Bernardin & Stiefelhagen 2008 (:mod:`omnibench.evaluation.clear`). Pairs may match
    when the configured rule accepts them; the distance fed to the accumulator is
    ``1 - IoU`` for the ``iou`` rule (MOTP reported as the mean IoU) and the centre
    distance in pixels for the centre rules (MOTP in px). Counts sum over clips.

    Parameters
    ----------
    matching : {"centre_in_box", "centre_distance", "iou"}
        Matching rule of tracks to ground truth; decides the distance and MOTP's unit.
    """

    def __init__(self, *, matching: MatchingName = "centre_in_box") -> None:
        self.matching = matching

    @property
    def iou_distances(self) -> bool:
        """True when the distances are ``1 - IoU``."""
        return self.matching == "iou"

    def distances(self, scores: PairScores) -> np.ndarray:
        """The distance matrix of one frame: ``1 - IoU`` or pixels, NaN where the pair may not match."""
        value = 1.0 - scores.iou if self.iou_distances else scores.distance_px
        return np.where(scores.valid, value, np.nan)

    def summarise(self, jobs: Sequence[JobEvaluation]) -> dict[str, Any]:
        """MOTA, MOTP (``motp_unit``), recall, precision, switch ratio and the CLEAR counts over ``jobs``."""
        return {k: v for k, v in _clear_counts(jobs).items() if k not in IDENTITY_KEYS}


@registry.metrics.register("identity")
class Identity:
    """Identity metrics IDF1, IDP, IDR with IDTP, IDFP, IDFN after a global one-to-one id assignment (spec §7.3).

    Ristani et al. 2016: object ids are assigned to track ids maximising the frames in
    which they are within the matching distance (the pairs CLEAR-MOT may match, hence
    no settings of its own); counts sum over clips.
    """

    def summarise(self, jobs: Sequence[JobEvaluation]) -> dict[str, Any]:
        """IDF1, IDP, IDR and their counts over ``jobs``."""
        summary = _clear_counts(jobs)
        return {k: summary[k] for k in IDENTITY_KEYS}


@registry.metrics.register("hota")
class Hota:
    """HOTA, DetA, AssA, DetRe, DetPr, AssRe, AssPr, LocA over 19 thresholds, as TrackEval 1.3.0 (spec §7.3).

    Luiten et al. 2021 (:mod:`omnibench.evaluation.hota`). The similarity is the IoU for
    the ``iou`` rule, else ``max(0, 1 - d / tau)`` with ``d`` the centre distance and
    ``tau = distance_threshold_px`` (``max(5, 0.5 * GT diagonal)`` when None; RECON, like
    TrackEval's Euclidean similarity). Sequences combine as TrackEval does.

    Parameters
    ----------
    matching : {"centre_in_box", "centre_distance", "iou"}
        Matching rule; ``iou`` uses the IoU as similarity.
    distance_threshold_px : float or None
        ``tau`` of the centre similarity, px; None = ``max(5, 0.5 * GT diagonal)``.
    """

    def __init__(self, *, matching: MatchingName = "centre_in_box",
                 distance_threshold_px: DistanceThreshold = None) -> None:
        self.matching = matching
        self.distance_threshold_px = distance_threshold_px

    def similarity(self, scores: PairScores, gt_boxes: np.ndarray) -> np.ndarray:
        """The similarity matrix in ``[0, 1]`` of one frame (rows: ``gt_boxes`` ``x, y, w, h``)."""
        if self.matching == "iou":
            return scores.iou
        if self.distance_threshold_px is not None:
            tau = np.full((len(gt_boxes), 1), self.distance_threshold_px)
        else:
            tau = np.maximum(5.0, 0.5 * np.hypot(gt_boxes[:, 2], gt_boxes[:, 3]))[:, None]
        return np.clip(1.0 - scores.distance_px / tau, 0.0, None)

    def summarise(self, jobs: Sequence[JobEvaluation]) -> dict[str, float]:
        """HOTA and its components over ``jobs``."""
        return hota_mod.combine(j.tracking.hota for j in jobs if j.tracking is not None).summary()


@registry.metrics.register("timing")
class Timing:
    """Per-stage ms/frame (median, p95, mean) after a warm-up, with the CPU and the processing size (spec §7.1 Speed).

    Parameters
    ----------
    timing_warmup_frames : int
        Frames at the start of each job excluded from the statistics.
    """

    def __init__(self, *, timing_warmup_frames: FrameCount = 10) -> None:
        self.timing_warmup_frames = timing_warmup_frames

    def samples(self, timings: pd.DataFrame) -> dict[str, np.ndarray]:
        """Per-stage ms samples of one job's timing table after the warm-up, plus ``total``."""
        return timing_mod.stage_samples(timings, self.timing_warmup_frames)

    def summarise(self, jobs: Sequence[JobEvaluation]) -> TimingSummary:
        """Samples pooled over ``jobs``, then summarised stage by stage."""
        return TimingSummary(stages=timing_mod.summarise(timing_mod.pool(j.timing for j in jobs)),
                             image_sizes=sorted([list(s) for s in {j.image_size for j in jobs}]),
                             cpu=timing_mod.cpu_model(), warmup_frames=self.timing_warmup_frames)
