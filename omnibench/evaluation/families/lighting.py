"""False positives and detection in steady light and during lighting events ([P] Sec. III-A; issue 15 item 3).

[P] Sec. III-A chose the GMM because outdoor light "sometimes changes sharply following the
changes of cloud conditions" and claims it is robust to that. Synthetic clips record, per
frame, whether the ground's illumination is changing sharply (``Clip.frame_conditions``,
:mod:`omnibench.clips.synth.lightmeter`: a RECON measure with its threshold); this family
splits the scored frames of such clips into *steady* and *event* frames and reports, for
each, the false-positive rate of the paper reading (``FP / (TP + duplicates + FP)``, as the
``false_positives`` family) with a bootstrap interval over frames (the detections of one
frame are correlated), and the frame-level detection rate of the annotated objects with a
bootstrap interval over objects (an object's frames are correlated; an object seen in both
populations is a unit of each; on a clip without track ids, blocks of frames,
:mod:`omnibench.evaluation.units`). Clips without a lighting record (real footage) are left out
and named; only exhaustively annotated clips give FP rates.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from omnibench import registry
from omnibench.evaluation.bootstrap import cell_rng
from omnibench.evaluation.detection import DUPLICATE, FP, TP
from omnibench.evaluation.family import JobInput, Metric, MetricFamily, ReportTable, ratio
from omnibench.evaluation.intervals import unit_interval
from omnibench.evaluation.params import BootstrapParams, ClassParams
from omnibench.evaluation.units import block_frames, unit_keys

if TYPE_CHECKING:
    import pandas as pd

#: The two frame populations, in report order.
CONDITIONS = ("steady", "event")


class LightingParams(ClassParams, BootstrapParams):
    """Bootstrap and class settings, shared with the other families."""


@dataclass(frozen=True, slots=True)
class LightingCounts:
    """One job's per-frame counts and lighting flags (frames in scored order)."""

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
        ``fp / (tp + fp)`` and its bootstrap interval over frames (NaN without detections or exhaustive clips).
    instances, hits : int
        Annotated instances of the reported classes and those detected (one-to-one or by the group rule).
    detection_rate, detection_rate_low, detection_rate_high : float
        ``hits / instances`` and its bootstrap interval over objects.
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


@dataclass(frozen=True, slots=True)
class LightingSummary:
    """Steady and event frames of the clips with a lighting record; ``skipped_clips`` had none."""

    steady: LightingCell
    event: LightingCell
    skipped_clips: list[str] = field(default_factory=list)


@registry.metrics.register("lighting")
class Lighting(MetricFamily):
    """FP rate and detection rate in steady-light and in lighting-event frames (spec §7.1, [P] Sec. III-A).

    Parameters
    ----------
    classes : list of str
        Reported classes (the detection rate pools them).
    bootstrap : int
        Resamples over frames (0 = no interval).
    confidence : float
        Confidence level of the intervals.
    seed : int
        Seed of the bootstrap.
    """

    section = "lighting"
    order = 25
    Params = LightingParams
    Summary = LightingSummary | None
    metrics = (
        Metric("lighting: *.fp_rate", "lower", abs=0.01, title="FP rate by lighting", fmt=".1%"),
        Metric("lighting: *.detection_rate", "higher", abs=0.01, title="detection rate by lighting", fmt=".1%"),
    )
    report = ReportTable(
        "lighting", "Steady light and lighting events ([P] Sec. III-A)",
        "The paper claims its GMM is robust to sharp light changes. Frames inside a lighting event (the ground's "
        "illumination changing faster than the clip's recorded threshold, RECON) against steady frames; intervals "
        "are bootstraps over frames. configs/stress.yaml's sunny_clouds clip has such events; the paper-condition "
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
            "object": units,
            "detected": kept["group_detected"].to_numpy(bool).astype(np.int64),
        }).groupby(["event", "object"], as_index=False).agg(instances=("detected", "size"), hits=("detected", "sum"))
        return LightingCounts(
            exhaustive=job.clip.info.exhaustive, event=event[first:stop],
            tp=np.bincount(frame[(status == TP) | (status == DUPLICATE)], minlength=n)[:n].astype(np.int64),
            fp=np.bincount(frame[status == FP], minlength=n)[:n].astype(np.int64), objects=objects)

    def combine(self, jobs: Sequence[Any]) -> LightingSummary | None:
        """Steady and event cells pooled over the jobs with a lighting record; None when no job has one."""
        counts = [(j.clip_id, j.counts[self.section]) for j in jobs]
        recorded = [c for _, c in counts if c is not None]
        if not recorded:
            return None
        skipped = [clip for clip, c in counts if c is None]
        cells = {name: self._cell(recorded, name == "event") for name in CONDITIONS}
        return LightingSummary(steady=cells["steady"], event=cells["event"], skipped_clips=skipped)

    def _cell(self, counts: list[LightingCounts], event: bool) -> LightingCell:
        import pandas as pd

        p = self.params
        pick = [c.event == event for c in counts]
        frames = int(sum(m.sum() for m in pick))
        exhaustive = [(c, m) for c, m in zip(counts, pick, strict=True) if c.exhaustive]
        tp = np.concatenate([c.tp[m] for c, m in exhaustive]) if exhaustive else np.zeros(0, np.int64)
        fp = np.concatenate([c.fp[m] for c, m in exhaustive]) if exhaustive else np.zeros(0, np.int64)
        objects = pd.concat([c.objects[c.objects["event"] == event] for c in counts], ignore_index=True)
        per_object = objects.groupby("object", sort=True)[["hits", "instances"]].sum()
        hits, inst = per_object["hits"].to_numpy(np.int64), per_object["instances"].to_numpy(np.int64)
        name = CONDITIONS[int(event)]
        fp_low, fp_high = unit_interval(fp, tp + fp, resamples=p.bootstrap, confidence=p.confidence,
                                         rng=cell_rng(p.seed, f"lighting|{name}|fp_rate"))
        dr_low, dr_high = unit_interval(hits, inst, resamples=p.bootstrap, confidence=p.confidence,
                                         rng=cell_rng(p.seed, f"lighting|{name}|detection_rate"))
        n_tp, n_fp = int(tp.sum()), int(fp.sum())
        return LightingCell(frames=frames, tp=n_tp, fp=n_fp, fp_rate=ratio(n_fp, n_tp + n_fp), fp_rate_low=fp_low,
                            fp_rate_high=fp_high, instances=int(inst.sum()), hits=int(hits.sum()),
                            detection_rate=ratio(int(hits.sum()), int(inst.sum())), detection_rate_low=dr_low,
                            detection_rate_high=dr_high)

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
        """Per detector and population: frames, FP rate and detection rate with intervals."""
        import pandas as pd

        rows = []
        for m in methods:
            summary = m.sections.get(self.section)
            if m.tracker is not None or summary is None:
                continue
            for name in CONDITIONS:
                cell: LightingCell = getattr(summary, name)
                rows.append({"method": m.label, "frames": name, "n frames": cell.frames,
                             "FP rate": _rate_text(cell.fp_rate, cell.fp_rate_low, cell.fp_rate_high),
                             "detection rate": _rate_text(cell.detection_rate, cell.detection_rate_low,
                                                          cell.detection_rate_high)})
        return pd.DataFrame(rows)


def _rate_text(rate: float, low: float, high: float) -> str:
    if math.isnan(rate):
        return "-"
    interval = "" if math.isnan(low) or math.isnan(high) else f" [{100 * low:.1f}, {100 * high:.1f}]"
    return f"{100 * rate:.1f} %{interval}"
