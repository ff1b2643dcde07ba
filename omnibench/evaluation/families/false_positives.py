"""False-positive rate FP / (TP + FP) with a bootstrap interval over clips and blocks of frames, FP per frame and per minute.

Intervals: docs/metrics.md, Intervals; units: :mod:`omnibench.evaluation.units`.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from omnibench import registry
from omnibench.evaluation.bootstrap import cell_rng
from omnibench.evaluation.detection import DUPLICATE, FP, IGNORED, TP
from omnibench.evaluation.family import JobInput, Metric, MetricFamily, ratio
from omnibench.evaluation.intervals import UNITS, IntervalKind, checked_kind, rate_interval, wilson_interval
from omnibench.evaluation.notes import NO_DETECTIONS_SCORED, NO_EXHAUSTIVE_CLIP, NO_FRAME_SCORED, NOT_EXHAUSTIVE
from omnibench.evaluation.params import BootstrapParams
from omnibench.evaluation.units import frame_blocks, frames_per_block

if TYPE_CHECKING:
    from omnibench.evaluation.paired import UnitCounts

#: Confidence level of the Wilson fallback interval (``metrics.json`` written before the bootstrap existed).
WILSON_CONFIDENCE = 0.95


@dataclass(frozen=True, slots=True)
class FalsePositiveCounts:
    """One job's detection outcomes and, per scored frame, its detections on an object and its false positives.

    The per-frame arrays are in scored-frame order; a run's combination keeps them grouped by
    the job's clip (``JobEvaluation.clip_id``) and cuts them into blocks of 1 s at the job's
    frame rate (:func:`omnibench.evaluation.units.frame_blocks`).
    """

    exhaustive: bool
    tp: int
    fp: int
    ignored: int
    duplicates: int
    frames: int
    minutes: float
    tp_frames: np.ndarray
    fp_frames: np.ndarray
    dup_frames: np.ndarray


@dataclass(frozen=True, slots=True)
class FalsePositiveSummary:
    """False positives of the exhaustively annotated clips ([P] Table 1, RECON ``FP / (TP + FP)``).

    A detection is a true positive when it lies on an annotated object (matched one-to-one,
    or a *duplicate*: a fragment or second detection of an object already matched) and a
    false positive when it lies on none (RECON, ``docs/reconstructions.md#false-positive-rate``; see
    :mod:`omnibench.evaluation.detection`).

    Parameters
    ----------
    tp, fp, ignored : int
        One-to-one matched, false-positive and removed (ignored-object) detections.
    frames : int
        Scored frames.
    minutes : float
        Scored duration.
    fp_rate : float
        ``FP / (TP + duplicates + FP)``: detections on no object over all detections (NaN when skipped).
    fp_per_frame, fp_per_minute : float
        ``FP / frames`` and ``FP / minutes``.
    skipped_clips : list of str
        Clips left out because their annotation is not exhaustive.
    note : str
        Why something was skipped (empty when nothing was).
    fp_rate_low, fp_rate_high : float
        Interval of ``fp_rate`` at the settings' ``confidence``
        (:func:`omnibench.evaluation.intervals.rate_interval`): with at least ``MIN_CLUSTERS``
        exhaustive clips with detections, the two-stage bootstrap of those clips and of the
        blocks of 1 s of scored frames within them (the detections of one frame and of
        neighbouring frames are correlated, and so are the frames of one scene); with fewer,
        the percentile bootstrap of the blocks alone. NaN without resamples, with fewer than
        ``MIN_UNITS`` blocks with detections, and in files written before it existed.
    duplicates : int
        Detections on an object that another detection already matched.
    fp_rate_one_to_one : float
        The strict rate ``(FP + duplicates) / (TP + duplicates + FP)`` of one-to-one matching.
    fp_rate_one_to_one_low, fp_rate_one_to_one_high : float
        Its interval over the same clips and blocks (a detector that breaks objects into
        fragments scores well on the paper reading and badly on this one).
    detections_per_match : float
        ``(TP + duplicates) / TP``: detections on an object per matched object (1 = no
        fragmentation), NaN without matches.
    fp_rate_units : int
        Blocks of 1 s of scored frames with at least one detection: the units of the interval
        (0 in files written before it existed; single frames in files written before the
        blocks).
    fp_rate_clusters : int
        Clips those blocks come from (0 in files written before it existed).
    fp_rate_interval, fp_rate_one_to_one_interval : {"clustered", "units", "none"}
        How each interval was made (:data:`omnibench.evaluation.intervals.IntervalKind`):
        over clips and their blocks, over the blocks of fewer than ``MIN_CLUSTERS`` clips
        (what files written before it existed read), or none (NaN bounds).
    """

    tp: int
    fp: int
    ignored: int
    frames: int
    minutes: float
    fp_rate: float
    fp_per_frame: float
    fp_per_minute: float
    skipped_clips: list[str] = field(default_factory=list)
    note: str = ""
    fp_rate_low: float = math.nan
    fp_rate_high: float = math.nan
    duplicates: int = 0
    fp_rate_one_to_one: float = math.nan
    fp_rate_one_to_one_low: float = math.nan
    fp_rate_one_to_one_high: float = math.nan
    detections_per_match: float = math.nan
    fp_rate_units: int = 0
    fp_rate_clusters: int = 0
    fp_rate_interval: IntervalKind = UNITS
    fp_rate_one_to_one_interval: IntervalKind = UNITS

    def __post_init__(self) -> None:
        object.__setattr__(self, "fp_rate_interval", checked_kind(self.fp_rate_interval, self.fp_rate_low,
                                                                  self.fp_rate_high))
        object.__setattr__(self, "fp_rate_one_to_one_interval",
                           checked_kind(self.fp_rate_one_to_one_interval, self.fp_rate_one_to_one_low,
                                        self.fp_rate_one_to_one_high))


@registry.metrics.register("false_positives")
class FalsePositives(MetricFamily[FalsePositiveSummary | None]):
    """False-positive rate FP / (TP + FP) with a bootstrap CI over frames, FP per frame and per minute (docs/metrics.md).

    [P] Table 1's "false positive rate" with the RECON denominator ``TP + FP``, where a
    true positive is any detection on an annotated object (duplicates of a matched object
    included; the strict one-to-one rate is reported beside it as ``fp_rate_one_to_one``). Only
    exhaustively annotated clips count (elsewhere an unmatched detection may be an
    unlabelled mover). The interval resamples *blocks of 1 s* of scored frames of those
    clips, each carrying its FP and TP + FP counts, because the detections of one frame and
    of neighbouring frames are correlated (one background flicker gives several), and, with
    at least ``MIN_CLUSTERS`` clips, the clips first (their scenes differ): docs/metrics.md,
    Intervals. Seeded by ``seed`` and the name ``false_positives|fp_rate``. Its figure and
    table are drawn by the report's false-positive section.

    Parameters
    ----------
    bootstrap : int
        Resamples (0 = no interval).
    confidence : float
        Confidence level of the interval.
    seed : int
        Seed of the bootstrap.
    """

    section = "false_positives"
    order = 20
    Params = BootstrapParams
    params: BootstrapParams
    Summary = FalsePositiveSummary | None
    metrics = (
        Metric("false_positives: fp_rate", "lower", abs=0.01, title="false-positive rate", fmt=".1%"),
        Metric("false_positives: fp_rate_one_to_one", "lower", abs=0.01, title="false-positive rate (one-to-one)",
               fmt=".1%"),
        Metric("false_positives: detections_per_match", "lower", rel=0.05, title="detections per matched object"),
        Metric("false_positives: fp_per_frame", "lower", rel=0.05, title="FP per frame"),
        Metric("false_positives: fp", "lower", rel=0.05, title="false positives", fmt="d"),
        Metric("false_positives: tp", "higher", rel=0.05, title="true positives", fmt="d"),
    )
    #: Names mixed into the bootstrap seeds of the paper and the strict rate.
    CELL = "false_positives|fp_rate"
    STRICT_CELL = "false_positives|fp_rate_one_to_one"

    def compute(self, job: JobInput) -> FalsePositiveCounts:
        """Outcome counts of one job and its per-frame TP + duplicate and FP counts."""
        info = job.clip.info
        if not info.exhaustive:
            job.notes.append(f"{info.clip_id}: false-positive rate not reported: {NOT_EXHAUSTIVE}")
        first, stop = job.frames
        n = max(0, stop - first)
        status = job.det_matches["status"].to_numpy(str)
        frame = job.det_matches["frame"].to_numpy(np.int64) - first
        tp = np.bincount(frame[(status == TP) | (status == DUPLICATE)], minlength=n)[:n]
        fp = np.bincount(frame[status == FP], minlength=n)[:n]
        dup = np.bincount(frame[status == DUPLICATE], minlength=n)[:n]
        return FalsePositiveCounts(
            exhaustive=info.exhaustive, tp=int((status == TP).sum()), fp=int((status == FP).sum()),
            ignored=int((status == IGNORED).sum()), duplicates=int((status == DUPLICATE).sum()), frames=n,
            minutes=n / float(info.fps) / 60.0 if info.fps > 0 else 0.0,
            tp_frames=tp.astype(np.int64), fp_frames=fp.astype(np.int64), dup_frames=dup.astype(np.int64))

    def combine(self, jobs: Sequence[Any]) -> FalsePositiveSummary | None:
        """The summary over the exhaustive clips of ``jobs``; None when there is none.

        The per-frame counts of each job are summed over blocks of 1 s at the job's frame rate
        and labelled with its clip, the clusters of the interval.
        """
        counts = [j.counts[self.section] for j in jobs]
        exhaustive = [(j, c) for j, c in zip(jobs, counts, strict=True) if c.exhaustive]
        skipped = [j.clip_id for j, c in zip(jobs, counts, strict=True) if not c.exhaustive]
        if not exhaustive:
            return None
        tp_blocks, fp_blocks, dup_blocks, clips = [], [], [], []
        for j, c in exhaustive:
            block = frames_per_block(j.fps)
            tp_blocks.append(frame_blocks(c.tp_frames, block))
            fp_blocks.append(frame_blocks(c.fp_frames, block))
            dup_blocks.append(frame_blocks(c.dup_frames, block))
            clips.append(np.full(len(tp_blocks[-1]), str(j.clip_id)))
        tp_b, fp_b, dup_b = (np.concatenate(x) for x in (tp_blocks, fp_blocks, dup_blocks))
        clip_of = np.concatenate(clips)
        p = self.params
        paper = rate_interval(fp_b, tp_b + fp_b, clip_of, resamples=p.bootstrap, confidence=p.confidence,
                              rng=cell_rng(p.seed, self.CELL))
        strict = rate_interval(fp_b + dup_b, tp_b + fp_b, clip_of, resamples=p.bootstrap, confidence=p.confidence,
                               rng=cell_rng(p.seed, self.STRICT_CELL))
        kept = [c for _, c in exhaustive]
        tp, fp = sum(c.tp for c in kept), sum(c.fp for c in kept)
        dup = sum(c.duplicates for c in kept)
        frames = sum(c.frames for c in kept)
        minutes = sum(c.minutes for c in kept)
        return FalsePositiveSummary(
            tp=tp, fp=fp, ignored=sum(c.ignored for c in kept), frames=frames, minutes=minutes,
            fp_rate=ratio(fp, tp + dup + fp), fp_per_frame=ratio(fp, frames), fp_per_minute=ratio(fp, minutes),
            skipped_clips=skipped, note=f"skipped {', '.join(skipped)}: {NOT_EXHAUSTIVE}" if skipped else "",
            fp_rate_low=paper.low, fp_rate_high=paper.high, duplicates=dup,
            fp_rate_one_to_one=ratio(fp + dup, tp + dup + fp), fp_rate_one_to_one_low=strict.low,
            fp_rate_one_to_one_high=strict.high, detections_per_match=ratio(tp + dup, tp),
            fp_rate_units=paper.units, fp_rate_clusters=paper.clusters, fp_rate_interval=paper.kind,
            fp_rate_one_to_one_interval=strict.kind)

    def units(self, summary: Any) -> dict[str, int]:
        """The blocks of 1 s with detections behind both FP rates (none in files written before they were kept)."""
        if summary is None or not summary.fp_rate_units:
            return {}
        return {"false_positives: fp_rate": summary.fp_rate_units,
                "false_positives: fp_rate_one_to_one": summary.fp_rate_units}

    def unit_counts(self, jobs: Sequence[Any], names: Collection[str]) -> dict[str, UnitCounts]:
        """Per block of 1 s of the exhaustive clips: FP (with duplicates for the strict rate) out of TP + FP."""
        from omnibench.evaluation.paired import UnitCounts

        wanted = [n for n in ("false_positives: fp_rate", "false_positives: fp_rate_one_to_one") if n in names]
        exhaustive = [(j, j.counts[self.section]) for j in jobs if j.counts[self.section].exhaustive]
        if not wanted or not exhaustive:
            return {}
        clips, keys, fp, strict, totals = [], [], [], [], []
        for j, c in exhaustive:
            block = frames_per_block(j.fps)
            tp_b, fp_b, dup_b = (frame_blocks(x, block) for x in (c.tp_frames, c.fp_frames, c.dup_frames))
            clips.append(np.full(len(tp_b), str(j.clip_id)))
            keys.append(np.arange(len(tp_b)).astype(str))
            fp.append(fp_b)
            strict.append(fp_b + dup_b)
            totals.append(tp_b + fp_b)
        clip_of, key_of, total = np.concatenate(clips), np.concatenate(keys), np.concatenate(totals)
        hits = {"false_positives: fp_rate": np.concatenate(fp),
                "false_positives: fp_rate_one_to_one": np.concatenate(strict)}
        return {n: UnitCounts(clip_of, key_of, hits[n], total) for n in wanted}

    def withheld(self, summary: Any, tracker: str | None) -> list[tuple[str, str]]:
        """Every declared metric when no clip is exhaustively annotated (the section is None)."""
        return [] if summary is not None else [(m.name, NOT_EXHAUSTIVE) for m in self.metrics]

    def values(self, summary: Any) -> list[tuple[str, float, float, float]]:
        """The declared metrics; ``fp_rate`` with its interval (:func:`fp_interval`)."""
        out = super().values(summary)
        if summary is None:
            return out
        lo, hi = fp_interval(summary)
        strict = (summary.fp_rate_one_to_one_low, summary.fp_rate_one_to_one_high)
        intervals = {"false_positives: fp_rate": (lo, hi), "false_positives: fp_rate_one_to_one": strict}
        return [(n, v, *intervals.get(n, (a, b))) for n, v, a, b in out]


def fp_rate_absence(fp: FalsePositiveSummary | None) -> str | None:
    """Why a method has no false-positive rate, read from its section (None when it has one).

    No section: no clip is exhaustively annotated; no scored frame (a warm-up as long as the clips); no
    detection (TP + FP = 0) in the scored frames.
    """
    if fp is None:
        return NO_EXHAUSTIVE_CLIP
    if math.isfinite(fp.fp_rate):
        return None
    if fp.frames == 0:
        return NO_FRAME_SCORED
    return NO_DETECTIONS_SCORED


def fp_interval(fp: Any) -> tuple[float, float]:
    """The FP rate's 95 % interval: evaluation's (NaN when it has none), or a Wilson interval for older files.

    A file written before ``fp_rate_units`` existed has no record of its units: it gets
    the Wilson interval of ``FP / (TP + FP)``; a newer one keeps a NaN interval (too few frames).
    """
    lo, hi = getattr(fp, "fp_rate_low", math.nan), getattr(fp, "fp_rate_high", math.nan)
    if (math.isfinite(lo) and math.isfinite(hi)) or getattr(fp, "fp_rate_units", 0) > 0:
        return lo, hi
    return wilson_interval(fp.fp, fp.fp + fp.tp, WILSON_CONFIDENCE)
