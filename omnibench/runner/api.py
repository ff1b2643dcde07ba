"""The Python API: ``omnibench.run`` and ``omnibench.open_run``.

``run(config_or_path, **overrides)`` does what ``omnibench run`` does and returns the
finished :class:`~omnibench.runner.run.RunOutcome`; ``open_run(run_dir)`` loads a
finished run's typed results (metrics, per-job tables as pandas) for notebooks.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import pandas as pd

from omnibench.config import LoadedConfig, load_config, validate_mapping
from omnibench.errors import OmnibenchError
from omnibench.manifest import Manifest
from omnibench.runner.run import RunOutcome, execute

_EXECUTE_OPTIONS = ("run_dir", "workers", "executor", "address", "force", "quiet", "plain")


def run(config_or_path: str | Path | dict | LoadedConfig, **overrides: Any) -> RunOutcome:
    """Run a config and return its outcome.

    Parameters
    ----------
    config_or_path : str, Path, dict or LoadedConfig
        A YAML path, an already-parsed mapping, or a loaded config.
    **overrides
        ``run_dir``, ``workers``, ``executor``, ``address``, ``force``, ``quiet``, ``plain``
        go to the runner; any other key replaces that top-level config section
        (e.g. ``evaluation={...}``) before validation.
    """
    options = {k: overrides.pop(k) for k in list(overrides) if k in _EXECUTE_OPTIONS}
    options.setdefault("quiet", True)
    if isinstance(config_or_path, LoadedConfig):
        loaded = config_or_path
        if overrides:
            loaded = validate_mapping({**loaded.config.model_dump(mode="json"), **overrides}, loaded.source, loaded.base_dir)
    elif isinstance(config_or_path, dict):
        loaded = validate_mapping({**config_or_path, **overrides}, source="<mapping>", base_dir=".")
    else:
        loaded = load_config(config_or_path, overrides or None)
    return execute(loaded, **options)


@dataclass
class RunResults:
    """A finished run directory, opened for analysis."""

    run_dir: Path

    @cached_property
    def manifest(self) -> Manifest:
        """The run's manifest."""
        return Manifest.load(self.run_dir)

    @cached_property
    def metrics(self) -> Any:
        """The combined metrics (:class:`omnibench.evaluation.api.RunEvaluation`)."""
        from omnibench.evaluation.api import RunEvaluation

        return RunEvaluation.load(self.run_dir / "metrics.json")

    @cached_property
    def jobs(self) -> pd.DataFrame:
        """One row per evaluation job: clip, detector, trackers, detect job ids."""
        data = json.loads((self.run_dir / "jobs.json").read_text(encoding="utf-8"))
        return pd.DataFrame(data["evaluate"])

    def table(self, clip_id: str, detector: str, kind: str = "detections", tracker: str | None = None) -> pd.DataFrame:
        """A per-frame table of one clip x detector: ``detections``, ``timings``, ``pixels`` or ``tracks`` (give ``tracker``)."""
        from omnibench.runner.work import load_detect_tables

        rows = self.jobs[(self.jobs["clip_id"] == clip_id) & (self.jobs["detector"] == detector)]
        if rows.empty:
            raise OmnibenchError(str(self.run_dir), f"no job for clip {clip_id!r} and detector {detector!r}")
        row = rows.iloc[0]
        tables = load_detect_tables([self.run_dir / "jobs" / j for j in row["detect_jobs"]], list(row["trackers"]))
        if kind == "tracks":
            if tracker not in tables["tracks"]:
                raise OmnibenchError(str(self.run_dir), f"no tracker {tracker!r} ran on {detector!r}")
            return tables["tracks"][tracker]
        if kind not in ("detections", "timings", "pixels"):
            raise OmnibenchError(kind, "unknown table (detections, timings, pixels, tracks)")
        return tables[kind]


def open_run(run_dir: str | Path) -> RunResults:
    """Open a finished run directory."""
    run_dir = Path(run_dir)
    if not (run_dir / "manifest.json").is_file():
        raise OmnibenchError(str(run_dir), "not a run directory (no manifest.json)")
    if not (run_dir / "metrics.json").is_file():
        raise OmnibenchError(str(run_dir), "the run has no metrics.json (not finished? resume it with omnibench run --resume)")
    return RunResults(run_dir)
