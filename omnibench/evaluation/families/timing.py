"""Per-stage time per frame (median, p95, mean) after a warm-up, with the CPU and processing size (``docs/metrics.md``)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Annotated, Any

import numpy as np
from pydantic import Field

from omnibench import registry
from omnibench.clips.limits import MAX_CLIP_FRAMES
from omnibench.evaluation import timing as timing_mod
from omnibench.evaluation.family import JobInput, MetricFamily, numbers, to_plain
from omnibench.evaluation.params import NUMBER, Parameters
from omnibench.evaluation.timing import SharedStage, StageTiming


class TimingParams(Parameters):
    """Parameters of the timing statistics.

    Parameters
    ----------
    timing_warmup_frames : int
        Frames at the start of each job excluded from the statistics (at most
        :data:`~omnibench.clips.limits.MAX_CLIP_FRAMES`).
    """

    timing_warmup_frames: Annotated[int, Field(ge=0, le=MAX_CLIP_FRAMES), NUMBER] = Field(
        10, description="frames excluded from the timing statistics")


@dataclass(frozen=True, slots=True)
class TimingCounts:
    """One job's timed samples per stage, and ``shared_by`` of the stages it shared (aligned with them)."""

    samples: dict[str, np.ndarray]
    shared_by: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class TimingSummary:
    """Per-stage ms/frame with the CPU and the processing size.

    ``shared``: the stages measured once for several jobs of a pass over a clip, with their
    amortised cost (``docs/metrics.md``, timing; ``docs/internals.md``, Runner); their full time
    is in ``stages``.
    """

    stages: dict[str, StageTiming]
    image_sizes: list[list[int]]
    cpu: str
    warmup_frames: int
    shared: dict[str, SharedStage] = field(default_factory=dict)


@registry.metrics.register("timing")
class Timing(MetricFamily[TimingSummary]):
    """Per-stage ms/frame (median, p95, mean) after a warm-up, with the CPU and the processing size (docs/metrics.md).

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
    params: TimingParams
    Summary = TimingSummary

    def compute(self, job: JobInput) -> TimingCounts:
        """Per-stage ms samples of one job's timing table after the warm-up, plus ``total``, and their sharing."""
        warmup = self.params.timing_warmup_frames
        return TimingCounts(timing_mod.stage_samples(job.timings, warmup), timing_mod.shared_samples(job.timings, warmup))

    def combine(self, jobs: Sequence[Any]) -> TimingSummary:
        """Samples pooled over ``jobs``, then summarised stage by stage (shared stages also amortised)."""
        counts = [j.counts[self.section] for j in jobs]
        samples = timing_mod.pool(c.samples for c in counts)
        shared = timing_mod.pool_shared((c.samples, c.shared_by) for c in counts)
        return TimingSummary(stages=timing_mod.summarise(samples),
                             image_sizes=sorted([list(s) for s in {j.image_size for j in jobs}]),
                             cpu=timing_mod.cpu_model(), warmup_frames=self.params.timing_warmup_frames,
                             shared=timing_mod.summarise_shared(samples, shared))

    def rows(self, summary: Any) -> list[tuple[str, str, str, str, float]]:
        """The statistics of every stage (the stage in the ``bin`` column), then ``shared.*`` of the shared ones."""
        return [(self.section, "", stage, k, v) for stage, st in summary.stages.items()
                for k, v in numbers(to_plain(st))] + \
            [(self.section, "", stage, f"shared.{k}", v) for stage, sh in summary.shared.items()
             for k, v in numbers(to_plain(sh))]
