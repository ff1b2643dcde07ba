"""The quantities [P]'s claims are decided on, read from a run's typed evaluation (``docs/robustness.md``).

Each reader returns a :class:`~omnibench.evaluation.claims.Measured` (value, interval, number of
units) or None when the run does not have the quantity, so the claim is ``not_testable`` rather than
decided on a stand-in. Detection rates are read at the level a reading asks for (objects, the unit
[P] Sec. V-B counts, or frames); tracking figures, which the families report without an interval,
get one here from the run's clips: the percentile bootstrap of the pooled ratio over clips
(:data:`MIN_CLIPS` clips at least), since a tracker's errors on one clip are not independent.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from omnibench.evaluation.bins import DistanceBin
from omnibench.evaluation.bootstrap import cell_rng, ratio_interval
from omnibench.evaluation.claims import Measured
from omnibench.evaluation.detection_rate import ALL, DetectionRateCell, RateCI
from omnibench.evaluation.families.detection_rate import cell_at, class_bins
from omnibench.evaluation.families.lighting import LightingCell
from omnibench.evaluation.families.motion import state_cells, within_state
from omnibench.evaluation.families.timing import TimingSummary
from omnibench.evaluation.results import MethodEvaluation, RunEvaluation
from omnibench.paper.readings import FpRateReading, Level

#: The sections the claims read clip by clip (a reading's evaluation combines only these per clip).
BY_CLIP_SECTIONS = ("tracking",)
#: Fewest clips with which a tracking figure gets an interval over clips (as for units, ``docs/metrics.md``).
MIN_CLIPS = 5
#: Which false-positive rate a reading decides Table 1 on (``omnibench.paper.readings``).
FpReading = FpRateReading


@dataclass(frozen=True, slots=True)
class RunView:
    """A run's evaluation seen by method label, with the bootstrap settings of its intervals."""

    evaluation: RunEvaluation

    def detector(self, label: str) -> MethodEvaluation | None:
        """The detector-only method whose detector label is ``label`` (None when the run has none)."""
        for method in self.evaluation.methods.values():
            if method.tracker is None and method.detector == label:
                return method
        return None

    def tracked(self, detector: str, tracker: str) -> MethodEvaluation | None:
        """The method of ``tracker`` on ``detector`` (None when the run has none)."""
        for method in self.evaluation.methods.values():
            if method.detector == detector and method.tracker == tracker:
                return method
        return None

    def per_clip(self, label: str) -> Iterator[MethodEvaluation]:
        """The method ``label`` (a method label) on each clip of the run, in clip order."""
        for clip in sorted(self.evaluation.by_clip):
            method = self.evaluation.by_clip[clip].get(label)
            if method is not None:
                yield method

    def bootstrap(self) -> tuple[int, float, int]:
        """``(resamples, confidence, seed)`` of the run's evaluation settings."""
        settings = self.evaluation.settings
        return settings.bootstrap, settings.confidence, settings.seed


def _from_rate(what: str, rc: RateCI, *, role: Literal["decides", "detail"] = "decides") -> Measured:
    return Measured(what, rc.rate, rc.low, rc.high, "%", n=rc.units or rc.total, role=role)


def motion_cell(method: MethodEvaluation, state: str, cls: str, bin_name: str) -> DetectionRateCell | None:
    """The detection-rate cell of a motion state (``moving``, ``moving within 25 m``, ``waiting``) of ``method``."""
    cell = cell_at(state_cells(method.motion_detection_rate, state), cls, bin_name)
    return cell if cell is not None and cell.frame.total else None


def detection(method: MethodEvaluation, state: str, cls: str, bin_name: str, level: Level, what: str
              ) -> tuple[Measured | None, Measured | None]:
    """The detection rate at ``level`` and its other level beside it, for one population of ``method``.

    Returns ``(deciding, detail)``. Where the object level has no object (clips without track ids)
    the frame level decides and the detail is None.
    """
    cell = motion_cell(method, state, cls, bin_name)
    if cell is None:
        return None, None
    frame = _from_rate(f"{what} (frames)", cell.frame)
    if not cell.object.total:
        return frame, None
    obj = _from_rate(f"{what} (objects)", cell.object)
    if level == "object":
        return obj, replace(frame, role="detail")
    return frame, replace(obj, role="detail")


def distance_bins(method: MethodEvaluation, state: str = "moving", cls: str = "all") -> list[str]:
    """The finite distance bins (``"0-5"`` ...) of a motion state of ``method``, nearest first."""
    labels = class_bins(state_cells(method.motion_detection_rate, state), cls)
    found = [(b, label) for label in labels if (b := DistanceBin.parse(label)) is not None]
    return [label for _, label in sorted(found)]


def classes(method: MethodEvaluation) -> list[str]:
    """The reported classes of ``method`` (``all`` left out)."""
    return [c for c in method.detection_rate if c != ALL]


def fp_rate(method: MethodEvaluation, reading: FpReading) -> Measured | None:
    """The false-positive rate of ``method`` in [P]'s reading or the one-to-one one (None when not reported)."""
    fp = method.false_positives
    if fp is None or not math.isfinite(fp.fp_rate):
        return None
    if reading == "paper":
        return Measured(method.label, fp.fp_rate, fp.fp_rate_low, fp.fp_rate_high, "%", n=fp.fp_rate_units)
    return Measured(method.label, fp.fp_rate_one_to_one, fp.fp_rate_one_to_one_low, fp.fp_rate_one_to_one_high,
                    "%", n=fp.fp_rate_units)


def tracker_figure(view: RunView, method: MethodEvaluation, figure: Literal["innovation", "matching_error"]
                   ) -> Measured | None:
    """A tracking figure of ``method`` with a bootstrap interval over the run's clips.

    ``innovation``: the mean ``|p_pred - p_det|`` in pixels ([P] Figs. 17-18); ``matching_error``:
    the share of associations whose detection belongs to another object ([P] Sec. V-B). The pooled
    value is the run's own; the interval resamples clips, each carrying its sum and count, and is
    NaN with fewer than :data:`MIN_CLIPS` clips.
    """
    tracking = method.tracking
    if tracking is None:
        return None
    if figure == "innovation":
        value, unit, what = tracking.innovation_px, "px", "mean innovation"
    else:
        value, unit, what = tracking.matching_error_rate, "%", "matching error rate"
    if value is None or not math.isfinite(value):
        return None
    sums, counts = [], []
    for clip_method in view.per_clip(method.label):
        t = clip_method.tracking
        if t is None:
            continue
        if figure == "innovation" and t.innovation_pairs and math.isfinite(t.innovation_px):
            sums.append(t.innovation_px * t.innovation_pairs)
            counts.append(t.innovation_pairs)
        elif figure == "matching_error" and t.associations:
            sums.append(float(t.wrong_associations))
            counts.append(t.associations)
    low = high = math.nan
    resamples, confidence, seed = view.bootstrap()
    if len(counts) >= MIN_CLIPS and resamples > 0:
        low, high = ratio_interval(np.asarray(sums, float), np.asarray(counts, float), resamples=resamples,
                                   confidence=confidence, rng=cell_rng(seed, f"paper|{figure}"))
    clips = len(counts) if counts else len(method.clips)
    return Measured(f"{method.label} {what} (over clips)", float(value), low, high, unit, n=clips)


def median_frame_ms(method: MethodEvaluation) -> tuple[float, int] | None:
    """The median time per frame of ``method`` over all its stages and its number of timed frames."""
    timing: TimingSummary | None = method.timing  # None: a method evaluated without the timing family
    if timing is None or "total" not in timing.stages:
        return None
    total = timing.stages["total"]
    if total.median_ms is None or not math.isfinite(total.median_ms):
        return None
    return float(total.median_ms), int(total.frames)


def lighting_cells(method: MethodEvaluation) -> tuple[LightingCell, LightingCell] | None:
    """The steady-light and lighting-event frame populations of ``method`` (None without a lighting record)."""
    lighting = method.lighting
    if lighting is None:
        return None
    return lighting.steady, lighting.event


def moving_objects_within(method: MethodEvaluation, distance_m: float = 25.0) -> dict[str, int]:
    """Moving objects seen within ``distance_m`` per reported class (and ``all``): the sample behind the claims.

    Counted from the object level of the ``moving within <d> m`` population (objects with a real
    identity only; empty when the run has no such population).
    """
    cells = state_cells(method.motion_detection_rate, within_state(distance_m))
    out = {}
    for cls in cells:
        cell = cell_at(cells, cls)
        if cell is not None:
            out[cls] = int(cell.object.total)
    return out


def run_sample(evaluation: RunEvaluation, distance_m: float = 25.0) -> dict[str, int]:
    """Moving objects within ``distance_m`` per class in the run's ground truth (the same for every detector)."""
    for method in evaluation.methods.values():
        if method.tracker is None:
            counts = moving_objects_within(method, distance_m)
            if counts:
                return counts
    return {}


def sample_text(counts: dict[str, int], distance_m: float = 25.0) -> str:
    """``moving objects within 25 m: 160 (vehicle 40, pedestrian 60, ...)``; empty without counts."""
    if not counts:
        return ""
    classes = ", ".join(f"{cls} {n}" for cls, n in counts.items() if cls != "all")
    total = counts["all"] if "all" in counts else sum(counts.values())
    return f"moving objects within {distance_m:g} m: {total} ({classes})"
