"""The sweep results of a run directory: ``sweep.parquet`` and ``sweep.csv`` (``docs/sweeps.md``).

A sweep run is an ordinary run directory whose ``sweep_points.json``
(:mod:`omnibench.sweeps.points`) lists its points. After ``metrics.json`` is written, the runner
calls :func:`write_sweep_results`, which writes the per-point table of
:func:`omnibench.sweeps.table.sweep_table` with the Pareto-front columns of
:func:`omnibench.sweeps.pareto.with_fronts`, as Parquet and as plain CSV. A run without points
gets neither file. :func:`sweep_results` reads the table back, writing it first when it is missing
(``omnibench report`` calls it, so older sweep runs gain the files).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from omnibench import storage
from omnibench.errors import OmnibenchError
from omnibench.evaluation.results import METRICS_FILE, RunEvaluation
from omnibench.sweeps.pareto import with_fronts
from omnibench.sweeps.points import load_points
from omnibench.sweeps.table import sweep_table

#: Files of a sweep run directory written here.
SWEEP_TABLE = "sweep.parquet"
SWEEP_CSV = "sweep.csv"


def build_sweep_table(run_dir: str | Path) -> pd.DataFrame | None:
    """The sweep table of a run directory with its front columns; None when the run has no sweep points."""
    run_dir = Path(run_dir)
    points = load_points(run_dir)
    if not points:
        return None
    metrics = run_dir / METRICS_FILE
    if not metrics.is_file():
        raise OmnibenchError(str(run_dir), f"the run has no {METRICS_FILE} (not finished?)")
    return with_fronts(sweep_table(RunEvaluation.load(metrics), points))


def write_sweep_results(run_dir: str | Path) -> list[Path]:
    """Write ``sweep.parquet`` and ``sweep.csv`` into a run directory with sweep points; ``[]`` without points."""
    table = build_sweep_table(run_dir)
    if table is None:
        return []
    run_dir = Path(run_dir)
    return [storage.write_parquet(run_dir / SWEEP_TABLE, table),
            storage.write_text(run_dir / SWEEP_CSV, table.to_csv(index=False))]


def sweep_results(run_dir: str | Path, *, write_missing: bool = True) -> pd.DataFrame | None:
    """The stored sweep table of a run; None when the run has no sweep points.

    Parameters
    ----------
    run_dir : str or Path
        A finished run directory.
    write_missing : bool
        When the table is missing, write it first (``omnibench report``); False builds it in memory
        and leaves the directory as it is (``omnibench compare``).
    """
    run_dir = Path(run_dir)
    if not load_points(run_dir):
        return None
    if not (run_dir / SWEEP_TABLE).is_file():
        if not write_missing:
            return build_sweep_table(run_dir)
        write_sweep_results(run_dir)
    return pd.read_parquet(run_dir / SWEEP_TABLE)
