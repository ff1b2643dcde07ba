"""The ``omnibench`` command-line interface (typer).

Conventions every command follows: input problems print ONE line
``error: <file or key>: <what is wrong>`` to stderr and exit 2; ``--debug`` (anywhere
on the command line) shows the traceback instead. Usage errors (a missing or unknown
option or argument) print the command's usage line before that one line, also exit 2.
Only typer's public API is used (typer vendors its own click since 0.26, so ``click``
is not a dependency). Commands of the sub-packages are
added by each package's ``commands.register(app)``.
"""

from __future__ import annotations

import importlib
import json
import sys
import traceback
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from omnibench._version import __version__
from omnibench.errors import OmnibenchError

app = typer.Typer(
    name="omnibench",
    help="Evaluate and benchmark moving-object detection and tracking on 360-degree intersection video.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)

_COMMAND_MODULES = (
    "omnibench.runner.commands",
    "omnibench.clips.commands",
    "omnibench.clips.synth.commands",
    "omnibench.evaluation.commands",
    "omnibench.reporting.commands",
    "omnibench.gate.commands",
    "omnibench.trackers.commands",
)
_LIST_KINDS = ("detectors", "trackers", "metrics", "presets")


def _version_callback(value: bool) -> None:
    if value:
        typer.echo(f"omnibench {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[bool, typer.Option("--version", callback=_version_callback, is_eager=True,
                                          help="Print the version and exit.")] = False,
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks instead of one-line errors.")] = False,
) -> None:
    """omnibench: detection and tracking benchmarks for 360-degree intersection cameras."""


@app.command()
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


def _readings_line(cfg) -> str:
    """What readings of [P] a run of ``cfg`` makes (``omnibench.paper.readings``, ``robustness:`` section)."""
    from omnibench.paper.readings import DEFAULT, rescoring_readings

    rob = cfg.robustness_settings
    rescore = [r.id for r in rescoring_readings() if r.id != DEFAULT.id] if rob.rescore else []
    rerun = ", ".join(rob.readings) or "none"
    return f"readings of [P]: re-scoring: {', '.join(rescore) or 'none'}; re-run: {rerun}"


@app.command("list")
def list_components(
    kind: Annotated[str, typer.Argument(help="detectors, trackers, metrics or presets")],
) -> None:
    """List registered components with their one-line summary and parameters."""
    from omnibench import registry

    if kind not in _LIST_KINDS:
        raise OmnibenchError(kind, f"unknown kind (choose from {', '.join(_LIST_KINDS)})")
    console = Console(width=160)
    if kind == "presets":
        from omnibench.clips.synth import presets

        table = Table("preset", "summary", title="synthetic scene presets")
        for name, summary in presets.describe().items():
            table.add_row(name, summary)
        console.print(table)
        return
    reg = {"detectors": registry.detectors, "trackers": registry.trackers, "metrics": registry.metrics}[kind]
    for info in reg.infos():
        shown = info.display_name if info.display_name != info.name else ""
        console.print(f"[bold]{escape(info.name)}[/bold]  {escape(shown)}")
        console.print(f"  {escape(info.summary)}")
        if info.params:
            table = Table("parameter", "type", "default", "description", show_edge=False, pad_edge=False)
            for p in info.params:
                table.add_row(escape(p.name), escape(p.type_repr), escape(repr(p.default)), escape(p.doc))
            console.print(table)
        console.print()


for _module in _COMMAND_MODULES:
    importlib.import_module(_module).register(app)


def _print_usage_error(exc: typer.TyperException, args: list[str]) -> None:
    """Print a command-line usage error: the command's usage line, then one ``error:`` line.

    ``exc.ctx`` (present on usage errors) knows the command whose usage to show; other
    Typer exceptions have only their message.
    """
    context = getattr(exc, "ctx", None)
    if context is not None:
        print(context.get_usage(), file=sys.stderr)
        where = context.command_path
    else:
        where = " ".join(["omnibench", *args[:1]])
    print(f"error: {where}: {exc.format_message()}", file=sys.stderr)


def main(argv: list[str] | None = None) -> None:
    """Entry point of the console script: run the app, turning errors into one line and exit 2."""
    args = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args
    try:
        code = app(args=args, prog_name="omnibench", standalone_mode=False)
        if isinstance(code, int) and code != 0:
            sys.exit(code)
    except OmnibenchError as exc:
        if debug:
            traceback.print_exc()
        print(exc.one_line(), file=sys.stderr)
        sys.exit(2)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.TyperException as exc:  # usage errors: missing or bad options and arguments
        if debug:
            traceback.print_exc()
        _print_usage_error(exc, args)
        sys.exit(2)
    except typer.Abort:
        print("error: interrupted", file=sys.stderr)
        sys.exit(130)
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        sys.exit(130)
    except Exception as exc:  # an unexpected failure still gets one line unless --debug
        if debug:
            traceback.print_exc()
        else:
            print(f"error: internal: {type(exc).__name__}: {exc} (rerun with --debug for the traceback)", file=sys.stderr)
        sys.exit(1)
