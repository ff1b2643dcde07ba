"""The root ``omnibench`` Typer app: its own options (``--version``, ``--debug``) and every command group on it.

Each command module of this package adds its commands with ``register(app)``. :data:`COMMANDS`
names every command with its module and its one-line summary, and the root group
(:class:`omnibench.cli.lazy.LazyGroup`) imports a command's module only when that command is
used: ``omnibench --version`` and ``omnibench --help`` import typer and this table alone, and the
library modules a command needs are imported inside the command when it runs.
"""

from __future__ import annotations

from typing import Annotated

import typer

from omnibench._version import __version__
from omnibench.cli.lazy import CommandEntry, LazyGroup

#: Every command of the app, in the order of ``omnibench --help``: name, module of :mod:`omnibench.cli`, summary.
COMMANDS: tuple[CommandEntry, ...] = (
    CommandEntry("validate", "validate",
                 "Validate a config file (keys, types, components, parameters, files) without running it."),
    CommandEntry("list", "components", "List registered components with their one-line summary and parameters."),
    CommandEntry("run", "run", "Run a config: generate clips, detect, track, evaluate, and write the report."),
    CommandEntry("sweep", "run",
                 "Run a config's parameter sweep (omnibench run does the same for a config with a sweep: section)."),
    CommandEntry("generate", "generate", "Render a synthetic intersection clip (THETA dual-fisheye or one downward "
                 "fisheye): frames, annotations, labels."),
    CommandEntry("generate-sheet", "generate",
                 "Render a contact sheet of a few frames of each preset (dual-fisheye and ERP with GT boxes)."),
    CommandEntry("generate-summary", "generate",
                 "Print distinct objects per class and 5 m distance bin, summed over clips or scenes."),
    CommandEntry("evaluate", "evaluate", "Score a result file against annotations (no config needed)."),
    CommandEntry("export", "export", "Export a run's tracks or detections (and with --gt its ground truth) for "
                 "TrackEval, pycocotools or CVAT."),
    CommandEntry("report", "report", "Rebuild report.html / summary.md and figures/ of a run from its stored results "
                 "(nothing is recomputed)."),
    CommandEntry("compare", "report", "Compare runs: the config diff, then the changes outside their paired interval, "
                 "the rest folded away."),
    CommandEntry("render", "report", "Write an overlay video as in [P] Fig. 14: detections, centres, estimates, "
                 "track ids, ground truth."),
    CommandEntry("baseline", "gate",
                 "Store a run's metrics as the baseline later runs are gated against (omnibench check)."),
    CommandEntry("check", "gate",
                 "Gate a run against a baseline: exit 1 when a metric got worse by more than its tolerance."),
    CommandEntry("tracker-head-on", "trackers", "Head-on crossing check of the paper tracker ([P] Sec. IV): in how "
                 "many seeded runs paper_kalman keeps both identities."),
    CommandEntry("clips", "clips", "Inspect and convert annotated clips."),
)


class RootGroup(LazyGroup):
    """The ``omnibench`` group: the commands of :data:`COMMANDS`, each module imported on use."""

    entries = COMMANDS


app = typer.Typer(
    name="omnibench",
    help="Evaluate and benchmark moving-object detection and tracking on 360-degree intersection video.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
    cls=RootGroup,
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
