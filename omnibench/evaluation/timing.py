"""Per-stage timing statistics (spec ``algorithms.md`` §7.1 "Speed").

Stage times (``gamma``, ``erp``, ``background``, ``morphology``, ``contours``,
``tracking`` ...) come from the timing records in milliseconds. The first
``timing_warmup_frames`` frames of a job are excluded (caches, allocations and lazy
initialisation make them slow, as detectron2 excludes its first iterations). Each
stage is summarised by its median, 95th percentile and mean ms/frame; ``total`` is the
per-frame sum of all stages. Raw per-frame samples are kept so that a run pools them
across clips before taking percentiles.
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
