"""False positives and detection in steady light and during lighting events ([P] Sec. III-A).

[P] Sec. III-A chose the GMM because outdoor light "sometimes changes sharply following the
changes of cloud conditions" and claims it is robust to that. Synthetic clips record, per
frame, whether the ground's illumination is changing sharply (``Clip.frame_conditions``,
:mod:`omnibench.clips.synth.lightmeter`: a RECON measure with its threshold); this family
splits the scored frames of such clips into *steady* and *event* frames and reports, for
each, the false-positive rate of the paper reading (``FP / (TP + duplicates + FP)``, as the
``false_positives`` family) with an interval over blocks of 1 s of frames (the detections of
one frame and of neighbouring frames are correlated; a block with frames of both populations
gives a unit to each), and the frame-level detection rate of the annotated objects with an
interval over objects (an object's frames are correlated; an object seen in both populations
is a unit of each; on a clip without track ids, blocks of frames,
:mod:`omnibench.evaluation.units`). With at least ``MIN_CLUSTERS`` clips behind a rate its
interval resamples the clips first (docs/metrics.md, Intervals). Clips without a lighting
record (real footage) are left out and named; only exhaustively annotated clips give FP rates.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from omnibench import registry
from omnibench.evaluation.bootstrap import lazy_cell_rng
from omnibench.evaluation.codes import sorted_codes
from omnibench.evaluation.detection import DUPLICATE, FP, TP
from omnibench.evaluation.family import JobInput, Metric, MetricFamily, ReportTable, ratio
from omnibench.evaluation.intervals import UNITS, IntervalKind, checked_kind, rate_interval
from omnibench.evaluation.params import BootstrapParams, ClassParams
from omnibench.evaluation.units import block_frames, frames_per_block, unit_keys

if TYPE_CHECKING:
    import pandas as pd

#: The two frame populations, in report order.
CONDITIONS = ("steady", "event")


class LightingParams(ClassParams, BootstrapParams):
    """Bootstrap and class settings, shared with the other families."""


@dataclass(frozen=True, slots=True)
class LightingCounts:
    """One job's per-frame counts and lighting flags (frames in scored order), and its per-unit detection counts.

    ``objects`` has the columns ``event``, ``clip``, ``object`` (unit key), ``instances`` and ``hits``.
    """

    exhaustive: bool
    event: np.ndarray
    tp: np.ndarray
    fp: np.ndarray
    objects: pd.DataFrame


@dataclass(frozen=True, slots=True)
class LightingCell:
    """The numbers of one frame population (steady or event frames).

    Parameters
    ----------
    frames : int
        Scored frames in the population.
    tp, fp : int
        Detections on an annotated object (duplicates included) and on none (exhaustive clips only).
    fp_rate, fp_rate_low, fp_rate_high : float
        ``fp / (tp + fp)`` and its interval over blocks of frames, and over clips with enough of
        them (NaN without detections or exhaustive clips).
    instances, hits : int
        Annotated instances of the reported classes and those detected (one-to-one or by the group rule).
    detection_rate, detection_rate_low, detection_rate_high : float
        ``hits / instances`` and its interval over objects, and over clips with enough of them.
    fp_rate_clusters, detection_rate_clusters : int
        Clips behind each rate's units (0 in files written before they existed).
    fp_rate_interval, detection_rate_interval : {"clustered", "units", "none"}
        How each interval was made (:data:`omnibench.evaluation.intervals.IntervalKind`; ``units``
        in files written before they existed, ``none`` whenever the bounds are NaN).
    """

    frames: int
    tp: int
    fp: int
    fp_rate: float
    fp_rate_low: float
    fp_rate_high: float
    instances: int
    hits: int
    detection_rate: float
    detection_rate_low: float
    detection_rate_high: float
    fp_rate_clusters: int = 0
    detection_rate_clusters: int = 0
    fp_rate_interval: IntervalKind = UNITS
    detection_rate_interval: IntervalKind = UNITS

    def __post_init__(self) -> None:
        object.__setattr__(self, "fp_rate_interval", checked_kind(self.fp_rate_interval, self.fp_rate_low,
                                                                  self.fp_rate_high))
        object.__setattr__(self, "detection_rate_interval",
                           checked_kind(self.detection_rate_interval, self.detection_rate_low,
                                        self.detection_rate_high))


@dataclass(frozen=True, slots=True)
class LightingSummary:
    """Steady and event frames of the clips with a lighting record; ``skipped_clips`` had none."""

    steady: LightingCell
    event: LightingCell
    skipped_clips: list[str] = field(default_factory=list)


@registry.metrics.register("lighting")
class Lighting(MetricFamily[LightingSummary | None]):
    """FP rate and detection rate in steady-light and in lighting-event frames (docs/metrics.md, [P] Sec. III-A).

    Parameters
    ----------
    classes : list of str
        Reported classes (the detection rate pools them).
    bootstrap : int
        Resamples (0 = no interval).
    confidence : float
        Confidence level of the intervals.
    seed : int
        Seed of the bootstrap.
    """

    section = "lighting"
    order = 25
    Params = LightingParams
    params: LightingParams
    Summary = LightingSummary | None
    metrics = (
        Metric("lighting: *.fp_rate", "lower", abs=0.01, title="FP rate by lighting", fmt=".1%"),
        Metric("lighting: *.detection_rate", "higher", abs=0.01, title="detection rate by lighting", fmt=".1%"),
    )
    report = ReportTable(
        "lighting", "Steady light and lighting events ([P] Sec. III-A)",
        "The paper claims its GMM is robust to sharp light changes. Frames inside a lighting event (the ground's "
        "illumination changing faster than the clip's recorded threshold, RECON) against steady frames; intervals "
        "are bootstraps over blocks of 1 s of frames (FP rate) and objects (detection rate), and over clips when "
        "there are at least 5. configs/stress.yaml's sunny_clouds clip has such events; the paper-condition "
        "scenes have none.",
        "lighting-table", "False positives and detection by lighting condition")

    def compute(self, job: JobInput) -> LightingCounts | None:
        """Per-frame TP, FP, instances and hits of one job; None when its clip has no lighting record."""
        import pandas as pd

        conditions = job.clip.frame_conditions
        if conditions is None:
            return None
        first, stop = job.frames
        n = max(0, stop - first)
        det = job.det_matches
        status = det["status"].to_numpy(str)
        frame = det["frame"].to_numpy(np.int64) - first
        gt = job.gt_matches
        kept = gt[~gt["ignore"].to_numpy(bool) & gt["cls"].isin(list(self.params.classes)).to_numpy(bool)]
        event = np.asarray(conditions.lighting_event, dtype=bool)
        frames = kept["frame"].to_numpy(np.int64)
        units, _ = unit_keys(frames, kept["object"].to_numpy(), job.clip.info.clip_id, block_frames(job.clip.info),
                             first)
        objects = pd.DataFrame({
            "event": event[frames],
            "clip": str(job.clip.info.clip_id),
            "object": units,
            "detected": kept["group_detected"].to_numpy(bool).astype(np.int64),
        }).groupby(["event", "clip", "object"], as_index=False).agg(instances=("detected", "size"),
                                                                    hits=("detected", "sum"))
        return LightingCounts(
            exhaustive=job.clip.info.exhaustive, event=event[first:stop],
            tp=np.bincount(frame[(status == TP) | (status == DUPLICATE)], minlength=n)[:n].astype(np.int64),
            fp=np.bincount(frame[status == FP], minlength=n)[:n].astype(np.int64), objects=objects)

    def combine(self, jobs: Sequence[Any]) -> LightingSummary | None:
        """Steady and event cells pooled over the jobs with a lighting record; None when no job has one."""
        counts = [(j.clip_id, j.counts[self.section]) for j in jobs]
        recorded = [(j, j.counts[self.section]) for j in jobs if j.counts[self.section] is not None]
        if not recorded:
            return None
        skipped = [clip for clip, c in counts if c is None]
        cells = {name: self._cell(recorded, name == "event") for name in CONDITIONS}
        return LightingSummary(steady=cells["steady"], event=cells["event"], skipped_clips=skipped)

    def _cell(self, recorded: list[tuple[Any, LightingCounts]], event: bool) -> LightingCell:
        """One population's cell from ``(job, counts)`` pairs; FP units are blocks of 1 s at each job's frame rate."""
        p = self.params
        frames = 0
        tp_parts, fp_parts, clip_parts = [], [], []
        # clips as codes in the sorted order of their names (the order the clustered bootstrap visits them in)
        clip_code = {name: k for k, name in enumerate(sorted({str(job.clip_id) for job, _ in recorded}))}
        for job, c in recorded:
            pick = c.event == event
            frames += int(pick.sum())
            if not c.exhaustive:
                continue
            block = np.arange(len(pick)) // frames_per_block(job.fps)
            n_blocks = int(block[-1]) + 1 if len(block) else 0
            tp_parts.append(np.bincount(block[pick], weights=c.tp[pick], minlength=n_blocks).astype(np.int64))
            fp_parts.append(np.bincount(block[pick], weights=c.fp[pick], minlength=n_blocks).astype(np.int64))
            clip_parts.append(np.full(n_blocks, clip_code[str(job.clip_id)], dtype=np.int64))
        tp = np.concatenate(tp_parts) if tp_parts else np.zeros(0, np.int64)
        fp = np.concatenate(fp_parts) if fp_parts else np.zeros(0, np.int64)
        fp_clips = np.concatenate(clip_parts) if clip_parts else np.zeros(0, np.int64)
        hits, inst, object_clips = _per_object(recorded, event)
        name = CONDITIONS[int(event)]
        fp_ci = rate_interval(fp, tp + fp, fp_clips, resamples=p.bootstrap, confidence=p.confidence,
                              rng=lazy_cell_rng(p.seed, f"lighting|{name}|fp_rate"))
        dr_ci = rate_interval(hits, inst, object_clips, resamples=p.bootstrap,
                              confidence=p.confidence, rng=lazy_cell_rng(p.seed, f"lighting|{name}|detection_rate"))
        n_tp, n_fp = int(tp.sum()), int(fp.sum())
        return LightingCell(frames=frames, tp=n_tp, fp=n_fp, fp_rate=ratio(n_fp, n_tp + n_fp), fp_rate_low=fp_ci.low,
                            fp_rate_high=fp_ci.high, instances=int(inst.sum()), hits=int(hits.sum()),
                            detection_rate=ratio(int(hits.sum()), int(inst.sum())), detection_rate_low=dr_ci.low,
                            detection_rate_high=dr_ci.high, fp_rate_clusters=fp_ci.clusters,
                            detection_rate_clusters=dr_ci.clusters, fp_rate_interval=fp_ci.kind,
                            detection_rate_interval=dr_ci.kind)

    def method_notes(self, summary: Any) -> list[str]:
        """Name the clips without a lighting record."""
        if summary is not None and summary.skipped_clips:
            return [f"lighting: no lighting record for {', '.join(summary.skipped_clips)} (real footage)"]
        return []

    def values(self, summary: Any) -> list[tuple[str, float, float, float]]:
        """The FP and detection rates of both populations with their intervals."""
        if summary is None:
            return []
        out = []
        for name in CONDITIONS:
            cell: LightingCell = getattr(summary, name)
            out.append((f"lighting: {name}.fp_rate", cell.fp_rate, cell.fp_rate_low, cell.fp_rate_high))
            out.append((f"lighting: {name}.detection_rate", cell.detection_rate, cell.detection_rate_low,
                        cell.detection_rate_high))
        return out

    def table(self, methods: Sequence[Any]) -> pd.DataFrame:
        """Per detector and population: frames, FP rate and detection rate with intervals.

        A population without frames (no lighting event in the run's clips) has no row.
        """
        import pandas as pd

        rows = []
        for m in methods:
            summary = m.sections.get(self.section)
            if m.tracker is not None or summary is None:
                continue
            for name in CONDITIONS:
                cell: LightingCell = getattr(summary, name)
                if not cell.frames:
                    continue
                rows.append({"method": m.label, "frames": name, "n frames": cell.frames,
                             "FP rate": _rate_text(cell.fp_rate, cell.fp_rate_low, cell.fp_rate_high),
                             "detection rate": _rate_text(cell.detection_rate, cell.detection_rate_low,
                                                          cell.detection_rate_high)})
        return pd.DataFrame(rows)


def _per_object(recorded: list[tuple[Any, LightingCounts]], event: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hits and instances of every (clip, object) in the frames of one condition, in sorted (clip, object) order (as
    a sorted groupby gives them), and each one's clip as a code in the sorted order of the clip names."""
    rows = [c.objects[c.objects["event"].to_numpy(bool) == event] for _, c in recorded]
    if not any(len(r) for r in rows):
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64)
    clip, clips = sorted_codes(np.concatenate([r["clip"].to_numpy(dtype=object) for r in rows]))
    obj, objects = sorted_codes(np.concatenate([r["object"].to_numpy(dtype=object) for r in rows]))
    keys, group = np.unique(clip * len(objects) + obj, return_inverse=True)
    group = group.reshape(-1)
    hits = np.bincount(group, weights=np.concatenate([r["hits"].to_numpy(np.int64) for r in rows]),
                       minlength=len(keys)).astype(np.int64)
    inst = np.bincount(group, weights=np.concatenate([r["instances"].to_numpy(np.int64) for r in rows]),
                       minlength=len(keys)).astype(np.int64)
    return hits, inst, keys // len(objects)


def _rate_text(rate: float, low: float, high: float) -> str:
    if math.isnan(rate):
        return "-"
    interval = "" if math.isnan(low) or math.isnan(high) else f" [{100 * low:.1f}, {100 * high:.1f}]"
    return f"{100 * rate:.1f} %{interval}"
