"""The root ``omnibench`` Typer app: its own options (``--version``, ``--debug``) and every command group on it.

Each command module of this package adds its commands with ``register(app)``; they are
imported here by name, so the command line is one static import graph. Importing this
module builds the app from typer and the command modules alone: the library modules a
command needs are imported inside the command when it runs.
"""

from __future__ import annotations

from typing import Annotated

import typer

from omnibench._version import __version__
from omnibench.cli import clips, components, evaluate, export, gate, generate, report, run, trackers, validate
from omnibench.cli.helptext import SwitchesWithoutTypeGroup

app = typer.Typer(
    name="omnibench",
    help="Evaluate and benchmark moving-object detection and tracking on 360-degree intersection video.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
    cls=SwitchesWithoutTypeGroup,
)


def _version_callback(value: bool) -> None:
    if value:
        typer.echo(f"omnibench {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[bool, typer.Option("--version", callback=_version_callback, is_eager=True,
                                          help="Print the version and exit.")] = False,
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks instead of one-line errors (accepted anywhere on the command line).")] = False,
) -> None:
    """omnibench: detection and tracking benchmarks for 360-degree intersection cameras."""


for _group in (validate, components, run, clips, generate, evaluate, export, report, gate, trackers):
    _group.register(app)
