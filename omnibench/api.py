"""The Python API: ``omnibench.run`` and ``omnibench.open_run``.

``run(config_or_path, **overrides)`` does what ``omnibench run`` does (execute the
config, then write its report) and returns the finished
:class:`~omnibench.runner.run.RunOutcome`; ``open_run(run_dir)`` loads a finished run's
typed results (metrics, per-job tables as pandas) for notebooks.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import pandas as pd

from omnibench.config import LoadedConfig, load_config, validate_mapping
from omnibench.errors import OmnibenchError
from omnibench.evaluation.results import RunEvaluation
from omnibench.manifest import Manifest
from omnibench.reporting.report import build_report, report_processes
from omnibench.rundir import RunDirectory
from omnibench.runner.phases import PhaseClock
from omnibench.runner.run import Failure, RunOutcome, describe, execute, finish

_EXECUTE_OPTIONS = ("run_dir", "workers", "executor", "address", "force", "quiet", "plain")
#: Per-frame tables of :meth:`RunResults.table`.
TABLE_KINDS = ("detections", "timings", "pixels", "tracks")


def run(config_or_path: str | Path | dict | LoadedConfig, **overrides: Any) -> RunOutcome:
    """Run a config, write its report, and return the outcome.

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
            loaded = validate_mapping({**loaded.config.model_dump(mode="json"), **overrides}, loaded.source, loaded.base_dir,
                                      references=loaded.references)
    elif isinstance(config_or_path, dict):
        loaded = validate_mapping({**config_or_path, **overrides}, source="<mapping>", base_dir=".")
    else:
        loaded = load_config(config_or_path, overrides or None)
    return execute(loaded, **options, then=lambda outcome, pool: report(loaded, outcome, pool=pool))


def report(loaded: LoadedConfig, outcome: RunOutcome, step: Callable[[str], None] | None = None,
           pool: Executor | None = None) -> Path | None:
    """Write the report of a run that :func:`execute` finished, in the config's formats.

    A report that fails with an unexpected error is recorded as a failure of the run
    (status ``failed``, exit 1) rather than raised; an input error is raised. ``step`` is called with a few words
    as each step of the report starts (:func:`omnibench.reporting.build_report`). The figures are drawn on as many
    processes as the run's executor had workers (:func:`report_processes`): on ``pool``, the run's own workers,
    when :func:`execute` passes them (its ``then``), else on processes started for the report.
    """
    formats = loaded.config.report.formats
    if not formats:
        return None
    try:
        with PhaseClock(outcome.phases).phase("report"):
            paths = build_report(outcome.run_dir, formats, step, processes=report_processes(outcome.run_dir),
                                 pool=pool)
    except OmnibenchError:
        raise
    except Exception as exc:
        outcome.failures.append(Failure("report", "-", "report", describe(exc)))
        finish(Manifest.load(outcome.run_dir), outcome.run_dir, outcome)
        return None
    outcome.report = paths[0] if paths else None
    finish(Manifest.load(outcome.run_dir), outcome.run_dir, outcome)
    return outcome.report


@dataclass
class RunResults:
    """A finished run directory, opened for analysis.

    Parameters
    ----------
    run_dir : Path
        The run directory; opening it checks it is a finished run (one-line error otherwise).
    """

    run_dir: Path

    def __post_init__(self) -> None:
        self.directory = RunDirectory(self.run_dir)

    @cached_property
    def manifest(self) -> Manifest:
        """The run's manifest."""
        return Manifest.load(self.run_dir)

    @property
    def metrics(self) -> RunEvaluation:
        """The combined metrics."""
        return self.directory.evaluation

    @cached_property
    def jobs(self) -> pd.DataFrame:
        """One row per evaluation job: clip, detector, trackers, detect job ids."""
        return pd.DataFrame([e.to_json() for e in self.directory.jobs.evaluate])

    def table(self, clip_id: str, detector: str, kind: str = "detections", tracker: str | None = None) -> pd.DataFrame:
        """A per-frame table of one clip x detector: ``detections``, ``timings``, ``pixels`` or ``tracks`` (give ``tracker``)."""
        if kind not in TABLE_KINDS:
            raise OmnibenchError(kind, f"unknown table ({', '.join(TABLE_KINDS)})")
        entry = self.directory.eval_job(clip_id, detector)
        if kind == "tracks":
            return self.directory.tracks(entry, str(tracker))
        tables = self.directory.detect_tables(entry, [])
        return {"detections": tables.detections, "timings": tables.timings, "pixels": tables.pixels}[kind]


def open_run(run_dir: str | Path) -> RunResults:
    """Open a finished run directory."""
    return RunResults(Path(run_dir))
