"""The ``omnibench run`` and ``omnibench sweep`` commands (CLI layer: execute the config, then write the report)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from omnibench.clips.limits import MAX_WORKERS
from omnibench.errors import OmnibenchError

#: The options ``run`` and ``sweep`` share.
Resume = Annotated[Path | None, typer.Option("--resume", help="Finish this interrupted run directory (its config is the one it recorded).")]
Force = Annotated[bool, typer.Option("--force", help="Recompute every job, ignoring the cache.")]
Workers = Annotated[int | None, typer.Option("--workers", min=1, max=MAX_WORKERS,
                                             help=f"Worker processes, 1 to {MAX_WORKERS} (default: one per CPU core).")]
Executor = Annotated[str | None, typer.Option("--executor", help="Where jobs run: local (worker processes here) or dask (a cluster; default: the config's).")]
Address = Annotated[str | None, typer.Option("--address", help="Address of the dask scheduler, tcp://HOST:PORT (with --executor dask; docs/cluster.md).")]
Quiet = Annotated[bool, typer.Option("--quiet", "-q", help="Print only warnings, errors and the final summary (no progress).")]
RunDir = Annotated[Path | None, typer.Option("--run-dir", help="Write the run here (default: a new "
                                             "<name>-<UTC>-<hash> folder under the config's runs_dir).")]


def register(app: typer.Typer) -> None:
    """Add ``run`` and ``sweep`` to ``app``."""

    @app.command()
    def run(
        config: Annotated[str | None, typer.Argument(help="Config YAML (omit with --resume).")] = None,
        resume: Resume = None, force: Force = False, workers: Workers = None, executor: Executor = None,
        address: Address = None, quiet: Quiet = False, run_dir: RunDir = None,
    ) -> None:
        """Run a config: generate clips, detect, track, evaluate, and write the report."""
        _run(config, resume, force, workers, executor, address, quiet, run_dir, sweep_only=False)

    @app.command()
    def sweep(
        config: Annotated[str | None, typer.Argument(help="Config YAML with a sweep: section (omit with --resume).")]
        = None,
        resume: Resume = None, force: Force = False, workers: Workers = None, executor: Executor = None,
        address: Address = None, quiet: Quiet = False, run_dir: RunDir = None,
    ) -> None:
        """Run a config's parameter sweep (omnibench run does the same for a config with a sweep: section)."""
        _run(config, resume, force, workers, executor, address, quiet, run_dir, sweep_only=True)


def _run(config: str | None, resume: Path | None, force: bool, workers: int | None, executor: str | None,
         address: str | None, quiet: bool, run_dir: Path | None, sweep_only: bool) -> None:
    from omnibench import rundir
    from omnibench.api import report
    from omnibench.config import load_config
    from omnibench.runner.executors import check_address
    from omnibench.runner.progress import RunProgress
    from omnibench.runner.run import execute
    from omnibench.runner.summary import print_summary

    if executor not in (None, "local", "dask"):
        raise OmnibenchError("--executor", f"unknown executor {executor!r} (local or dask)")
    if address is not None:
        check_address(address, "--address")
    if resume is not None:
        if config is not None:
            raise OmnibenchError("--resume", "give either a CONFIG or --resume RUN_DIR, not both")
        loaded = rundir.resume_config(resume)
    elif config is None:
        raise OmnibenchError("run", "give a CONFIG file (for example configs/sunny.yaml) or --resume RUN_DIR")
    else:
        loaded = load_config(config)
    if sweep_only and not loaded.points:
        raise OmnibenchError(loaded.source, "has no sweep: section (run it with omnibench run)")
    if run_dir is not None:
        if resume is not None:
            raise OmnibenchError("--run-dir", "give either --run-dir or --resume RUN_DIR, not both")
        rundir.require_new(run_dir, inputs=(config,))
    steps = RunProgress(quiet=quiet)
    outcome = execute(loaded, run_dir=resume or run_dir, workers=workers, executor=executor, address=address,
                      force=force, quiet=quiet,
                      then=lambda done, pool: report(loaded, done, lambda what: steps.step("report", what), pool))
    print_summary(outcome)
    if outcome.exit_code:
        raise typer.Exit(outcome.exit_code)
