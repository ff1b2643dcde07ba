"""Per-stage timing statistics (``docs/metrics.md``).

Stage times (``gamma``, ``erp``, ``background``, ``morphology``, ``contours``,
``tracking`` ...) come from the timing records in milliseconds. The first
``timing_warmup_frames`` frames of a job are excluded (caches, allocations and lazy
initialisation make them slow, as detectron2 excludes its first iterations). Each
stage is summarised by its median, 95th percentile and mean ms/frame; ``total`` is the
per-frame sum of all stages. Raw per-frame samples are kept so that a run pools them
across clips before taking percentiles.

Shared stages (``docs/internals.md``, Runner): when one pass over a clip feeds several
jobs, a stage computed once for several of them (the front end, a shared foreground) is
recorded in each of their tables with ``shared_by`` (the number of jobs that used that very
measurement). Its time counts in full in every job's stage and ``total`` statistics (what the
stage costs that configuration); :class:`SharedStage` also gives its amortised cost,
``ms / shared_by``. Tables without the column (older runs) hold unshared stages only.
"""

from __future__ import annotations

import platform
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

#: Name of the per-frame sum of all stages.
TOTAL = "total"


#: Column of a timing table: jobs that share a stage's measurement (1 = timed for this job alone).
SHARED_BY = "shared_by"


@dataclass(frozen=True, slots=True)
class SharedStage:
    """A stage measured once for several jobs of a pass, over ``frames`` timed frames.

    Parameters
    ----------
    shared_frames : int
        Timed frames on which the measurement served more than one job.
    jobs_mean : float
        Mean number of jobs per measurement (``shared_by``; 1 on the frames it served one job).
    amortised_mean_ms : float
        Mean of ``ms / shared_by``: the stage's cost per job and frame once shared.
    frames : int
        Timed frames of the stage.
    """

    shared_frames: int
    jobs_mean: float
    amortised_mean_ms: float
    frames: int


@dataclass(frozen=True, slots=True)
class StageTiming:
    """Summary of one stage: ``median_ms``, ``p95_ms``, ``mean_ms`` over ``frames`` timed frames."""

    median_ms: float
    p95_ms: float
    mean_ms: float
    frames: int


def stage_samples(timings: pd.DataFrame, warmup_frames: int) -> dict[str, np.ndarray]:
    """Per-stage ms samples of one job, without its first ``warmup_frames`` frames, plus ``total``."""
    if timings.empty:
        return {}
    first = int(timings["frame"].min())
    kept = timings[timings["frame"] >= first + warmup_frames]
    out = {str(stage): group["ms"].to_numpy(float) for stage, group in kept.groupby("stage", sort=True)}
    if not kept.empty:
        out[TOTAL] = kept.groupby("frame", sort=True)["ms"].sum().to_numpy(float)
    return out


def shared_samples(timings: pd.DataFrame, warmup_frames: int) -> dict[str, np.ndarray]:
    """``shared_by`` of each timed sample of the stages shared on some frame (after the warm-up), in stage order.

    The arrays line up with :func:`stage_samples`'s; a stage never shared, and every stage of a
    table without the ``shared_by`` column, is left out.
    """
    if timings.empty or SHARED_BY not in timings.columns:
        return {}
    first = int(timings["frame"].min())
    kept = timings[timings["frame"] >= first + warmup_frames]
    out = {}
    for stage, group in kept.groupby("stage", sort=True):
        counts = group[SHARED_BY].to_numpy(np.int64)
        if (counts > 1).any():
            out[str(stage)] = counts
    return out


def pool_shared(jobs: Iterable[tuple[Mapping[str, np.ndarray], Mapping[str, np.ndarray]]]) -> dict[str, np.ndarray]:
    """``shared_by`` of the stages shared in any of ``jobs`` (``(samples, shared_by)`` pairs), aligned with :func:`pool`.

    A job's samples of such a stage that it did not share count 1 each.
    """
    jobs = list(jobs)
    shared = sorted({stage for _, counts in jobs for stage in counts})
    merged: dict[str, list[np.ndarray]] = {}
    for samples, counts in jobs:
        for stage in shared:
            if stage in samples:
                merged.setdefault(stage, []).append(counts.get(stage, np.ones(len(samples[stage]), np.int64)))
    return {k: np.concatenate(v) for k, v in merged.items()}


def summarise_shared(samples: Mapping[str, np.ndarray], shared_by: Mapping[str, np.ndarray]) -> dict[str, SharedStage]:
    """:class:`SharedStage` of every stage in ``shared_by`` (both pooled: :func:`pool`, :func:`pool_shared`)."""
    out = {}
    for stage, counts in shared_by.items():
        ms = samples.get(stage)
        if ms is None or len(ms) != len(counts) or not len(counts):
            continue
        out[stage] = SharedStage(int((counts > 1).sum()), float(np.mean(counts)), float(np.mean(ms / counts)),
                                 len(counts))
    return out


def pool(samples: Iterable[Mapping[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Concatenate the samples of several jobs stage by stage."""
    merged: dict[str, list[np.ndarray]] = {}
    for s in samples:
        for stage, values in s.items():
            merged.setdefault(stage, []).append(values)
    return {k: np.concatenate(v) for k, v in sorted(merged.items())}


def summarise(samples: Mapping[str, np.ndarray]) -> dict[str, StageTiming]:
    """Median, p95 and mean of each stage."""
    out = {}
    for stage, v in samples.items():
        if len(v):
            out[stage] = StageTiming(float(np.median(v)), float(np.percentile(v, 95)), float(np.mean(v)), len(v))
    return out


def cpu_model() -> str:
    """The CPU model name (``/proc/cpuinfo``), else ``platform.processor()``."""
    info = Path("/proc/cpuinfo")
    if info.is_file():
        for line in info.read_text(errors="replace").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()
