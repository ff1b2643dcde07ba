"""The ``omnibench validate`` command: check a config (or print its JSON Schema) without running it."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Annotated

import typer

from omnibench.errors import OmnibenchError

if TYPE_CHECKING:
    from omnibench.config import Config


def register(app: typer.Typer) -> None:
    """Add ``validate`` to ``app``."""
    app.command()(validate)


def validate(
    config: Annotated[str | None, typer.Argument(help="Config YAML to validate.")] = None,
    schema: Annotated[bool, typer.Option("--schema", help="Print the JSON Schema of the config and exit.")] = False,
) -> None:
    """Validate a config file (keys, types, components, parameters, files) without running it."""
    from omnibench.config import json_schema, load_config

    if schema:
        typer.echo(json.dumps(json_schema(), indent=2))
        return
    if config is None:
        raise OmnibenchError("validate", "give a CONFIG file or --schema")
    loaded = load_config(config)
    cfg = loaded.config
    typer.echo(f"{config}: valid ({len(cfg.clips)} clips, {len(cfg.detectors)} detectors, "
               f"{len(cfg.trackers)} trackers; hash {loaded.hash[:8]})")
    if loaded.points:
        methods = list(dict.fromkeys(p.method for p in loaded.points))
        per = ", ".join(f"{label} {sum(p.method == label for p in loaded.points)}" for label in methods)
        jobs = len(cfg.clips) * len(loaded.detectors)
        chunked = " (each split into frame chunks)" if cfg.executor.chunk_frames else ""
        typer.echo(f"sweep: {len(loaded.points)} points ({per}); the run has {len(loaded.detectors)} detectors and "
                   f"{len(loaded.trackers)} trackers: {jobs} detect jobs{chunked} and {jobs} evaluation jobs")
    typer.echo(_readings_line(cfg))


def _readings_line(cfg: Config) -> str:
    """What readings of [P] a run of ``cfg`` makes (``omnibench.paper.readings``, ``robustness:`` section)."""
    from omnibench.paper.readings import DEFAULT, rescoring_readings

    rob = cfg.robustness_settings
    rescore = [r.id for r in rescoring_readings() if r.id != DEFAULT.id] if rob.rescore else []
    rerun = ", ".join(rob.readings) or "none"
    return f"readings of [P]: re-scoring: {', '.join(rescore) or 'none'}; re-run: {rerun}"
