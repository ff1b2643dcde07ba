"""Per-stage time per frame (median, p95, mean) after a warm-up, with the CPU and processing size (spec §7.1 Speed)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np
from pydantic import Field

from omnibench import registry
from omnibench.evaluation import timing as timing_mod
from omnibench.evaluation.family import JobInput, MetricFamily, numbers, to_plain
from omnibench.evaluation.params import Parameters
from omnibench.evaluation.timing import StageTiming


class TimingParams(Parameters):
    """Parameters of the timing statistics.

    Parameters
    ----------
    timing_warmup_frames : int
        Frames at the start of each job excluded from the statistics.
    """

    timing_warmup_frames: Annotated[int, Field(ge=0)] = Field(10, description="frames excluded from the timing statistics")


@dataclass(frozen=True, slots=True)
class TimingSummary:
    """Per-stage ms/frame with the CPU and the processing size."""

    stages: dict[str, StageTiming]
    image_sizes: list[list[int]]
    cpu: str
    warmup_frames: int


@registry.metrics.register("timing")
class Timing(MetricFamily):
    """Per-stage ms/frame (median, p95, mean) after a warm-up, with the CPU and the processing size (spec §7.1 Speed).

    Timing depends on the machine and its load, so it declares no compared or gated
    metric; the report's timing section draws it.

    Parameters
    ----------
    timing_warmup_frames : int
        Frames at the start of each job excluded from the statistics.
    """

    section = "timing"
    order = 60
    Params = TimingParams
    Summary = TimingSummary

    def compute(self, job: JobInput) -> dict[str, np.ndarray]:
        """Per-stage ms samples of one job's timing table after the warm-up, plus ``total``."""
        return timing_mod.stage_samples(job.timings, self.params.timing_warmup_frames)

    def combine(self, jobs: Sequence[Any]) -> TimingSummary:
        """Samples pooled over ``jobs``, then summarised stage by stage."""
        return TimingSummary(stages=timing_mod.summarise(timing_mod.pool(j.counts[self.section] for j in jobs)),
                             image_sizes=sorted([list(s) for s in {j.image_size for j in jobs}]),
                             cpu=timing_mod.cpu_model(), warmup_frames=self.params.timing_warmup_frames)

    def rows(self, summary: Any) -> list[tuple[str, str, str, str, float]]:
        """The statistics of every stage (the stage in the ``bin`` column)."""
        return [(self.section, "", stage, k, v) for stage, st in summary.stages.items()
                for k, v in numbers(to_plain(st))]
