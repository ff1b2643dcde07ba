"""Detection rate of moving and of waiting objects (``docs/metrics.md``; [P] Figs. 16 and 19, Sec. III-A).

[P] evaluates the detection of *moving* objects, and argues (Sec. III-A) that background
subtraction was chosen over frame subtraction because the latter cannot detect pedestrians
waiting at the intersection. Objects that stand at a kerb or a red light are therefore
scored apart: ``moving`` is the headline analogue of Figs. 16 and 19 (class x distance bin),
the ``waiting`` states (all waiting objects, and by the time stood still so far: under 3 s,
3-10 s, over 10 s) are reported per class over all distances.

The motion state of each ground-truth instance comes from the clip
(:mod:`omnibench.clips.motion`: the ground rule for synthetic scenes, the box rule for real
clips with track ids); instances of unknown state (clips without identities) are in no
state here and only in the ``detection_rate`` family's ``all`` population. The rates,
object-level rule and intervals (over objects, and over clips with enough of them:
docs/metrics.md, Intervals) are those of :mod:`omnibench.evaluation.families.detection_rate`,
applied to the instances of each state; an object that moves and waits counts in both.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from omnibench import registry
from omnibench.evaluation.detection_rate import (
    ALL,
    OBJECT_COUNT_INPUT,
    DetectionRateCell,
    bin_labels,
    cell_units,
    count_table,
    detection_rates,
    object_counts,
)
from omnibench.evaluation.families.detection_rate import (
    LEVELS,
    DetectionRateParams,
    DetectionRateSummary,
    reported_levels,
)
from omnibench.evaluation.family import JobInput, Metric, MetricFamily, ReportTable
from omnibench.evaluation.notes import NO_OBJECTS
from omnibench.evaluation.units import block_frames

if TYPE_CHECKING:
    import pandas as pd

    from omnibench.evaluation.detection_rate import RateCI
    from omnibench.evaluation.paired import UnitCounts

#: Waiting-time buckets (seconds stood still so far), ``docs/metrics.md``: (name, lower bound, upper bound).
WAITING_BUCKETS = (("waiting <3 s", 0.0, 3.0), ("waiting 3-10 s", 3.0, 10.0), ("waiting >10 s", 10.0, np.inf))
#: Ranges over which moving objects are also pooled ([P] Sec. V-B: "within 25 m", Fig. 19: to 30 m), metres.
WITHIN_M = (25.0, 30.0)
#: The population of moving objects nearer than ``d`` metres (pooled over their distance bins).
def within_state(distance_m: float) -> str:
    """The state name of moving objects nearer than ``distance_m`` (``moving within 25 m``)."""
    return f"moving within {distance_m:g} m"


#: The states reported, in order: moving (per distance bin), waiting overall and by waiting time (all distances),
#: then moving objects pooled within each of :data:`WITHIN_M` (all distances below it, one bin).
STATES = ("moving", "waiting", *(name for name, _, _ in WAITING_BUCKETS), *(within_state(d) for d in WITHIN_M))
#: Bin label given to instances of the states reported over all distances only.
_NO_BIN = "-"


def state_masks(moving: np.ndarray, waiting_s: np.ndarray, distance_m: np.ndarray) -> dict[str, np.ndarray]:
    """Boolean masks of the instances in each of :data:`STATES` (unknown state or distance: in none)."""
    masks = {"moving": moving == 1.0, "waiting": moving == 0.0}
    for name, low, high in WAITING_BUCKETS:
        masks[name] = masks["waiting"] & (waiting_s >= low) & (waiting_s < high)
    with np.errstate(invalid="ignore"):
        for d in WITHIN_M:
            masks[within_state(d)] = masks["moving"] & (distance_m < d)
    return masks


#: The motion section: motion state -> class -> distance bin label -> cell (None: no track ids to tell motion).
MotionSummary = dict[str, dict[str, dict[str, DetectionRateCell]]] | None


def state_cells(summary: MotionSummary, state: str) -> DetectionRateSummary:
    """The ``class -> bin -> cell`` of motion state ``state`` (empty without a motion section or that state).

    Read its cells with :func:`~omnibench.evaluation.families.detection_rate.cell_at`.
    """
    return summary[state] if summary is not None and state in summary else {}


@registry.metrics.register("motion_detection_rate")
class MotionDetectionRate(MetricFamily[MotionSummary]):
    """Detection rate of moving objects per class x bin, and of waiting objects by waiting time (docs/metrics.md, [P] Fig. 16).

    Parameters
    ----------
    distance_bins_m, classes, object_fraction, group_rule, bootstrap, confidence, seed
        As for the ``detection_rate`` family (the same settings).
    """

    section = "motion_detection_rate"
    label = "motion detection rate"
    order = 12
    Params = DetectionRateParams
    params: DetectionRateParams
    Summary = MotionSummary
    metrics = (Metric("motion detection rate *", "higher", abs=0.01, title="detection rate by motion state", fmt=".1%"),)
    report = ReportTable(
        "motion", "Moving and waiting objects ([P] Figs. 16 and 19, Sec. III-A)",
        "Detection rate (frame level, 95 % bootstrap interval over objects, and over clips with at least 5) of moving "
        "objects, the analogue of the paper's figures, and of objects standing still by how long they have waited "
        "(motion state from the clip's ground truth; RECON rules in docs/formats.md).",
        "motion-table", "Detection rate by motion state, all classes")

    def compute(self, job: JobInput) -> pd.DataFrame | None:
        """Per (state, object, class, bin) instance and detection counts; None when no instance has a motion state."""
        import pandas as pd

        gt = job.gt_matches
        moving = gt["moving"].to_numpy(float)
        if not np.isfinite(moving).any():
            job.notes.append(f"{job.clip.info.clip_id}: motion state: {_why_no_state(job)}")
            return None
        p = self.params
        parts = []
        block = block_frames(job.clip.info)
        for state, mask in state_masks(moving, gt["waiting_s"].to_numpy(float),
                                       gt["distance_m"].to_numpy(float)).items():
            counts = object_counts(gt[OBJECT_COUNT_INPUT][mask], edges=p.distance_bins_m, classes=p.classes,
                                   group_rule=p.group_rule, object_prefix=job.clip.info.clip_id, block=block,
                                   first_frame=job.frames[0],
                                   one_bin=None if state == "moving" else _NO_BIN)  # the others: all distances
            parts.append(counts.assign(state=state))
        return pd.concat(parts, ignore_index=True)

    def combine(self, jobs: Sequence[Any]) -> dict[str, dict[str, dict[str, DetectionRateCell]]] | None:
        """``state -> class -> bin -> cell`` over the jobs whose clips carry a motion state; None when none does."""
        import pandas as pd

        counts = [c for c in (j.counts[self.section] for j in jobs) if c is not None]
        if not counts:
            return None
        pooled = pd.concat(counts, ignore_index=True)
        p = self.params
        # one table of codes for all states, split by state (a state's units keep their sorted order)
        table = count_table(pooled)
        state = pooled["state"].to_numpy(dtype=object)
        out = {}
        for state_name in STATES:
            out[state_name] = detection_rates(table.subset(state == state_name), edges=p.distance_bins_m,
                                              classes=p.classes,
                                              object_fraction=p.object_fraction, resamples=p.bootstrap,
                                              confidence=p.confidence, seed=p.seed + STATES.index(state_name))
        return out

    def method_notes(self, summary: Any) -> list[str]:
        """Say when no clip of the method carries a motion state."""
        if summary is None:
            return ["motion state: no scored object carries one (each clip's note says why); moving and waiting "
                    "objects are not scored apart"]
        return []

    def withheld(self, summary: Any, tracker: str | None) -> list[tuple[str, str]]:
        """The object level of every cell whose instances all come from clips without track ids."""
        return [(f"motion detection rate (object) {state} {cls} {b}", NO_OBJECTS)
                for state, classes in (summary or {}).items() for cls, bins in classes.items()
                for b, cell in bins.items() if cell.object_level_withheld]

    def values(self, summary: Any) -> list[tuple[str, float, float, float]]:
        """``motion detection rate (<level>) <state> <class> <bin>`` with its interval (withheld levels left out)."""
        return [(f"motion detection rate ({level}) {state} {cls} {b}", float(rc.rate), float(rc.low), float(rc.high))
                for state, cls, b, level, rc in _cells(summary)]

    def units(self, summary: Any) -> dict[str, int]:
        """The objects (or blocks of frames) behind every reported rate."""
        return {f"motion detection rate ({level}) {state} {cls} {b}": int(rc.units)
                for state, cls, b, level, rc in _cells(summary)}

    def unit_counts(self, jobs: Sequence[Any], names: Collection[str]) -> dict[str, UnitCounts]:
        """Per-unit counts of the requested ``motion detection rate (<level>) <state> <class> <bin>`` rates."""
        import pandas as pd

        parts = [c for c in (j.counts.get(self.section) for j in jobs) if c is not None]
        if not parts:
            return {}
        pooled = pd.concat(parts, ignore_index=True)
        p = self.params
        out = {}
        for state in STATES:
            sub = pooled[pooled["state"] == state]
            for cls in [*p.classes, ALL]:
                for b in [*bin_labels(p.distance_bins_m), ALL]:
                    for level in LEVELS:
                        name = f"motion detection rate ({level}) {state} {cls} {b}"
                        if name in names:
                            out[name] = cell_units(sub, cls=cls, bin_label=b, level=level,
                                                   object_fraction=p.object_fraction)
        return out

    def rows(self, summary: Any) -> list[tuple[str, str, str, str, float]]:
        """Rate, interval and counts per state, class, bin and level."""
        return [(f"{self.section}.{state}.{level}", cls, b, k, float(getattr(rc, k)))
                for state, cls, b, level, rc in _cells(summary) for k in ("rate", "low", "high", "hits", "total")]

    def table(self, methods: Sequence[Any]) -> pd.DataFrame:
        """Per detector: the frame-level rate of every state, all classes and distances, with its interval."""
        import pandas as pd

        rows = []
        for m in methods:
            summary = m.sections.get(self.section)
            if m.tracker is not None or not summary:
                continue
            row: dict[str, Any] = {"method": m.label}
            for state in STATES:
                cell = (summary.get(state) or {}).get(ALL, {}).get(ALL)
                row[state] = _cell_text(cell)
            rows.append(row)
        return pd.DataFrame(rows)


def _cells(summary: Any) -> Iterator[tuple[str, str, str, str, RateCI]]:
    """``(state, class, bin, level, RateCI)`` of every reported level of every cell of a section, in order."""
    for state, classes in (summary or {}).items():
        for cls, bins in classes.items():
            for b, cell in bins.items():
                for level in reported_levels(cell):
                    yield state, cls, b, level, getattr(cell, level)


def _cell_text(cell: DetectionRateCell | None) -> str:
    """``rate [low, high] (n instances)`` of a frame-level cell, ``-`` without instances."""
    if cell is None or not cell.frame.total:
        return "-"
    f = cell.frame
    interval = "" if not (np.isfinite(f.low) and np.isfinite(f.high)) else f" [{100 * f.low:.1f}, {100 * f.high:.1f}]"
    return f"{100 * f.rate:.1f} %{interval} (n = {f.total})"


def _why_no_state(job: JobInput) -> str:
    """Why no scored object of ``job``'s clip has a motion state (checked against the clip, in this order)."""
    if job.frames[1] <= job.frames[0]:
        return "no frame is scored"
    if job.gt_matches.empty:
        return "no annotated object in the scored frames"
    if not job.clip.info.has_track_ids:
        return "the clip has no track ids (the motion rules follow an object from frame to frame)"
    return "the annotation gives none and no scored object was followed long enough to tell (docs/formats.md)"
