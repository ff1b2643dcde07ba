"""Detection rate per class x ground-distance bin, frame and object level, with bootstrap intervals (``docs/metrics.md``)."""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping, Sequence
from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import Field, field_validator

from omnibench import registry
from omnibench.evaluation.bins import DistanceBin
from omnibench.evaluation.detection_rate import (
    ALL,
    DetectionRateCell,
    RateCI,
    bin_labels,
    cell_units,
    detection_rates,
    object_counts,
)
from omnibench.evaluation.family import JobInput, Metric, MetricFamily
from omnibench.evaluation.notes import FRAME_BLOCK_UNITS, NO_OBJECTS
from omnibench.evaluation.params import NUMBER, BootstrapParams, ClassParams, StrictBool
from omnibench.evaluation.units import block_frames

if TYPE_CHECKING:
    import pandas as pd

    from omnibench.evaluation.paired import UnitCounts

#: Farthest distance bin edge, metres (far beyond any camera's view of the ground).
MAX_DISTANCE_M = 100_000.0
#: Most distance bin edges (each bin is a cell of every class, level and method).
MAX_DISTANCE_BINS = 1_000

#: Levels of the rate: ground-truth instances (frames) and objects.
LEVELS = ("frame", "object")


class DetectionRateParams(ClassParams, BootstrapParams):
    """Parameters of the detection rate (``docs/reconstructions.md#distance-bins``, ``docs/reconstructions.md#frame-and-object-level``, RECON).

    Parameters
    ----------
    distance_bins_m : list of float
        Edges of the ground-distance bins, metres (increasing, in ``0 ..`` :data:`MAX_DISTANCE_M`, at most
        :data:`MAX_DISTANCE_BINS` edges; 5 m to 35 m by default, RECON).
    object_fraction : float
        Object-level detection: detected in at least this fraction of its frames in a bin.
    group_rule : bool
        [P] Sec. V-A: one detection may satisfy all members of a walking group.
    """

    distance_bins_m: list[Annotated[float, Field(ge=0, le=MAX_DISTANCE_M), NUMBER]] = Field(
        default_factory=lambda: [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0], max_length=MAX_DISTANCE_BINS,
        description="edges of the ground-distance bins (m)")
    object_fraction: Annotated[float, Field(gt=0, le=1), NUMBER] = Field(
        0.5, description="object level: detected in at least this fraction of its frames in a bin")
    group_rule: StrictBool = Field(True, description="[P] Sec. V-A: one detection may satisfy a walking group")

    @field_validator("distance_bins_m")
    @classmethod
    def _increasing(cls, v: list[float]) -> list[float]:
        if len(v) < 2 or any(b <= a for a, b in zip(v, v[1:], strict=False)) or v[0] < 0:
            raise ValueError("distance bin edges must be >= 0, at least two, strictly increasing")
        return v


def reported_levels(cell: DetectionRateCell) -> tuple[str, ...]:
    """The levels a cell reports: both, or the frame level alone when its object level is withheld."""
    return LEVELS[:1] if cell.object_level_withheld else LEVELS


#: The detection-rate section: class -> distance bin label (``DistanceBin.label``, ``all``, ``unknown``) -> cell.
DetectionRateSummary = dict[str, dict[str, DetectionRateCell]]
#: A level of the rate (:data:`LEVELS`).
Level = Literal["frame", "object"]


def class_bins(summary: DetectionRateSummary, cls: str = ALL) -> dict[str, DetectionRateCell]:
    """The cells of class ``cls`` by bin label (empty when the section has no such class)."""
    return summary[cls] if cls in summary else {}


def cell_at(summary: DetectionRateSummary, cls: str = ALL, bin_label: str = ALL) -> DetectionRateCell | None:
    """The cell of class ``cls`` and bin ``bin_label`` (``DistanceBin.label``, ``all``, ``unknown``), or None."""
    bins = class_bins(summary, cls)
    return bins[bin_label] if bin_label in bins else None


def pooled_within(bins: Mapping[str, DetectionRateCell], max_m: float, level: Level = "frame") -> tuple[float, int]:
    """``sum(hits) / sum(total)`` over the finite bins ending at or before ``max_m``: ``(rate, instances)``.

    ``bins`` are the cells of one class (:func:`class_bins`); NaN rate when those bins hold nothing.
    """
    hits = total = 0
    for label, cell in bins.items():
        found = DistanceBin.parse(label)
        if found is not None and found.hi_m <= max_m:
            rc: RateCI = getattr(cell, level)
            hits += rc.hits
            total += rc.total
    return (hits / total if total else math.nan), total


@registry.metrics.register("detection_rate")
class DetectionRate(MetricFamily[DetectionRateSummary]):
    """Detection rate per class x ground-distance bin, frame- and object-level, bootstrap CIs (docs/metrics.md, [P] Fig. 16).

    RECON definitions (``docs/reconstructions.md#distance-bins``, ``docs/reconstructions.md#frame-and-object-level``; :mod:`omnibench.evaluation.detection_rate`):
    frame level = detected ground-truth instances / instances, object level = objects
    detected in at least ``object_fraction`` of their frames in the bin / objects; the
    intervals resample objects (their frames are correlated) and, when the units of a cell
    come from at least ``MIN_CLUSTERS`` clips, the clips first (their scenes differ;
    docs/metrics.md, Intervals). On clips without track ids the units are blocks of consecutive frames and
    the object level is not reported (:mod:`omnibench.evaluation.units`, RECON; ``docs/metrics.md``).
    Its figures are drawn by the report's detection-rate section.

    Parameters
    ----------
    distance_bins_m : list of float
        Edges of the ground-distance bins, metres.
    classes : list of str
        Reported classes (``all`` pools them).
    object_fraction : float
        Object-level detection threshold.
    group_rule : bool
        [P]'s walking-group rule.
    bootstrap : int
        Resamples (0 = no interval).
    confidence : float
        Confidence level of the intervals.
    seed : int
        Seed of the bootstrap.
    """

    section = "detection_rate"
    order = 10
    Params = DetectionRateParams
    params: DetectionRateParams
    Summary = DetectionRateSummary
    metrics = (Metric("detection rate *", "higher", abs=0.01, title="detection rate", fmt=".1%"),)

    def compute(self, job: JobInput) -> pd.DataFrame:
        """Per (unit, class, bin) instance and detection counts of one job (the bootstrap units)."""
        p = self.params
        info = job.clip.info
        block = block_frames(info)
        if block is not None:
            job.notes.append(f"{info.clip_id}: object-level detection rate not reported: {NO_OBJECTS}")
        return object_counts(job.gt_matches, edges=p.distance_bins_m, classes=p.classes, group_rule=p.group_rule,
                             object_prefix=info.clip_id, block=block, first_frame=job.frames[0])

    def combine(self, jobs: Sequence[Any]) -> dict[str, dict[str, DetectionRateCell]]:
        """``class -> bin -> DetectionRateCell`` of the objects of all ``jobs`` pooled."""
        import pandas as pd

        p = self.params
        counts = pd.concat([j.counts[self.section] for j in jobs], ignore_index=True)
        return detection_rates(counts, edges=p.distance_bins_m, classes=p.classes, object_fraction=p.object_fraction,
                               resamples=p.bootstrap, confidence=p.confidence, seed=p.seed)

    def values(self, summary: Any) -> list[tuple[str, float, float, float]]:
        """``detection rate (<level>) <class> <bin>`` with its bootstrap interval, class by class, bin by bin.

        An object level the cell withholds (:meth:`withheld`) is left out.
        """
        out = []
        for cls, bins in (summary or {}).items():
            for b, cell in bins.items():
                for level in reported_levels(cell):
                    rc: RateCI = getattr(cell, level)
                    out.append((f"detection rate ({level}) {cls} {b}", float(rc.rate), float(rc.low), float(rc.high)))
        return out

    def units(self, summary: Any) -> dict[str, int]:
        """The objects (or blocks of frames) behind every reported rate."""
        return {f"detection rate ({level}) {cls} {b}": int(getattr(cell, level).units)
                for cls, bins in (summary or {}).items() for b, cell in bins.items() for level in reported_levels(cell)}

    def unit_counts(self, jobs: Sequence[Any], names: Collection[str]) -> dict[str, UnitCounts]:
        """Per-unit counts of the requested ``detection rate (<level>) <class> <bin>`` rates."""
        import pandas as pd

        p = self.params
        parts = [j.counts[self.section] for j in jobs if j.counts.get(self.section) is not None]
        if not parts:
            return {}
        counts = pd.concat(parts, ignore_index=True)
        return {name: cell_units(counts, cls=cls, bin_label=b, level=level, object_fraction=p.object_fraction)
                for cls in [*p.classes, ALL] for b in [*bin_labels(p.distance_bins_m), ALL] for level in LEVELS
                if (name := f"detection rate ({level}) {cls} {b}") in names}

    def withheld(self, summary: Any, tracker: str | None) -> list[tuple[str, str]]:
        """The object level of every cell whose instances all come from clips without track ids."""
        return [(f"detection rate (object) {cls} {b}", NO_OBJECTS) for cls, bins in (summary or {}).items()
                for b, cell in bins.items() if cell.object_level_withheld]

    def method_notes(self, summary: Any) -> list[str]:
        """Say when some units are blocks of frames (clips without track ids)."""
        if any(cell.frame.frame_blocks for bins in (summary or {}).values() for cell in bins.values()):
            return [f"detection rate: {FRAME_BLOCK_UNITS}"]
        return []

    def rows(self, summary: Any) -> list[tuple[str, str, str, str, float]]:
        """Rate, interval and counts per class, bin and level (a withheld object level left out)."""
        out: list[tuple[str, str, str, str, float]] = []
        for cls, bins in (summary or {}).items():
            for b, cell in bins.items():
                for level in reported_levels(cell):
                    rc = getattr(cell, level)
                    out.extend((f"detection_rate.{level}", cls, b, k, float(getattr(rc, k)))
                               for k in ("rate", "low", "high", "hits", "total"))
        return out
