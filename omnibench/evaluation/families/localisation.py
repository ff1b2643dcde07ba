"""Recall, mean centre error and mean IoU of one-to-one matches, over every clip (``docs/reconstructions.md#matching``)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from omnibench import registry
from omnibench.evaluation.family import JobInput, Metric, MetricFamily, ReportTable, ratio
from omnibench.evaluation.params import ClassParams

if TYPE_CHECKING:
    import pandas as pd


@dataclass(frozen=True, slots=True)
class LocalisationCounts:
    """Per-job localisation counts: instances, matches and the sums behind the means."""

    instances: int
    matches: int
    centre_error_sum_px: float
    iou_sum: float


@dataclass(frozen=True, slots=True)
class LocalisationSummary:
    """Recall and localisation of matched detections (all reported classes, all distances).

    Parameters
    ----------
    instances, matches : int
        Ground-truth instances and those matched one-to-one (no group rule).
    recall : float
        ``matches / instances``.
    mean_centre_error_px : float
        Mean seam-aware distance from the detection centre to the ground-truth box centre.
    mean_iou : float
        Mean IoU of the matched pairs.
    """

    instances: int
    matches: int
    recall: float
    mean_centre_error_px: float
    mean_iou: float


@registry.metrics.register("localisation")
class Localisation(MetricFamily[LocalisationSummary]):
    """Recall, mean centre error (px) and mean IoU of one-to-one matches, every clip (docs/metrics.md, Matching).

    Counted over the non-ignored ground truth of the reported classes, all distances,
    without the group rule; reported for clips that are not exhaustive too (recall
    does not need every mover labelled).

    Parameters
    ----------
    classes : list of str
        Reported classes.
    """

    section = "localisation"
    order = 30
    Params = ClassParams
    params: ClassParams
    Summary = LocalisationSummary
    metrics = (
        Metric("localisation: recall", "higher", abs=0.01, title="recall", fmt=".3f"),
        Metric("localisation: mean_centre_error_px", "lower", rel=0.05, title="mean centre error (px)", fmt=".2f"),
        Metric("localisation: mean_iou", "higher", abs=0.01, title="mean IoU", fmt=".3f"),
    )
    report = ReportTable("localisation", "Recall and localisation",
                         "One-to-one matches, all reported classes and distances.", "localisation-table",
                         "Recall and localisation per detector")

    def compute(self, job: JobInput) -> LocalisationCounts:
        """Instances, matches and distance / IoU sums of one job's ground-truth match table."""
        gt = job.gt_matches
        reported = gt[~gt["ignore"] & gt["cls"].isin(self.params.classes)]
        matched = reported[reported["det"] >= 0]
        return LocalisationCounts(len(reported), len(matched), float(matched["distance_px"].sum()),
                                  float(matched["iou"].sum()))

    def combine(self, jobs: Sequence[Any]) -> LocalisationSummary:
        """Counts summed over ``jobs``, then the ratios."""
        counts = [j.counts[self.section] for j in jobs]
        instances = sum(c.instances for c in counts)
        matches = sum(c.matches for c in counts)
        return LocalisationSummary(
            instances=instances, matches=matches, recall=ratio(matches, instances),
            mean_centre_error_px=ratio(sum(c.centre_error_sum_px for c in counts), matches),
            mean_iou=ratio(sum(c.iou_sum for c in counts), matches))

    def table(self, methods: Sequence[Any]) -> pd.DataFrame:
        """Recall and localisation per detector (one-to-one matches, no group rule)."""
        import pandas as pd

        return pd.DataFrame([{"method": m.label, "instances": m.localisation.instances,
                              "matches": m.localisation.matches, "recall": m.localisation.recall,
                              "mean centre error (px)": m.localisation.mean_centre_error_px,
                              "mean IoU": m.localisation.mean_iou} for m in methods if m.tracker is None])
