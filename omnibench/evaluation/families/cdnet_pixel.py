"""CDnet per-pixel metrics of the foreground masks against label images, as the official scripts (``docs/metrics.md``)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from omnibench import registry
from omnibench.evaluation.family import JobInput, Metric, MetricFamily, ReportTable, numbers, to_plain
from omnibench.evaluation.pixel import CdnetMetrics, PixelConfusion, average_metrics

if TYPE_CHECKING:
    import pandas as pd


@dataclass(frozen=True, slots=True)
class PixelSummary:
    """CDnet pixel metrics: summed confusion, metrics per clip and their CDnet average."""

    confusion: PixelConfusion
    per_clip: dict[str, CdnetMetrics]
    mean: CdnetMetrics


@registry.metrics.register("cdnet_pixel")
class CdnetPixel(MetricFamily[PixelSummary | None]):
    """CDnet per-pixel Recall, Specificity, FPR, FNR, PWC, Precision, F-measure as the official scripts (docs/metrics.md).

    The per-frame confusion (:class:`~omnibench.evaluation.pixel.PixelConfusion`: 170,
    85 and pixels outside the ROI not counted, 50 negative and a shadow error) is
    accumulated over the scored frames of each clip with label images; the metrics are
    computed per clip from its summed confusion and averaged over clips, as CDnet does.
    It has no settings of its own.
    """

    section = "pixel"
    order = 40
    Summary = PixelSummary | None
    metrics = (
        Metric("pixel: recall", "higher", abs=0.01), Metric("pixel: precision", "higher", abs=0.01),
        Metric("pixel: f_measure", "higher", abs=0.01, title="F-measure"),
        Metric("pixel: fpr", "lower", abs=0.01, title="FPR"), Metric("pixel: fnr", "lower", abs=0.01, title="FNR"),
        Metric("pixel: pwc", "lower", rel=0.05, title="PWC"), Metric("pixel: specificity", "higher", abs=0.01),
    )
    report = ReportTable("pixel", "CDnet pixel metrics", "Per-pixel metrics against the CDnet-coded label images "
                         "(docs/metrics.md); clips without label images are not included.", "cdnet-table",
                         "CDnet metrics per detector and clip")

    def compute(self, job: JobInput) -> PixelConfusion | None:
        """The job's summed confusion (detector-only methods of clips with label images), else None."""
        if job.tracker_label is not None or job.pixel is None or job.pixel.frames == 0:
            return None
        return job.pixel

    def combine(self, jobs: Sequence[Any]) -> PixelSummary | None:
        """Summed confusion, per-clip metrics and their CDnet mean; None without label images."""
        with_pixels = [(j.clip_id, j.counts[self.section]) for j in jobs if j.counts[self.section] is not None]
        if not with_pixels:
            return None
        total = PixelConfusion()
        for _, confusion in with_pixels:
            total = total + confusion
        per_clip = {clip: confusion.metrics() for clip, confusion in with_pixels}
        return PixelSummary(confusion=total, per_clip=per_clip, mean=average_metrics(per_clip.values()))

    def values(self, summary: Any) -> list[tuple[str, float, float, float]]:
        """The declared metrics of the CDnet mean over clips."""
        return [] if summary is None else super().values(summary.mean)

    def rows(self, summary: Any) -> list[tuple[str, str, str, str, float]]:
        """The numbers of the CDnet mean over clips."""
        return [] if summary is None else [(self.section, "", "", k, v) for k, v in numbers(to_plain(summary.mean))]

    def table(self, methods: Sequence[Any]) -> pd.DataFrame:
        """CDnet metrics per detector and clip, plus the CDnet mean over clips (empty without label images)."""
        import pandas as pd

        rows = []
        for m in methods:
            if m.tracker is not None or m.pixel is None:
                continue
            for clip, metrics in [*m.pixel.per_clip.items(), ("mean of clips", m.pixel.mean)]:
                rows.append({"method": m.label, "clip": clip, **metrics.to_dict()})
        return pd.DataFrame(rows)
