"""The ``omnibench export`` command (registered on the app by :mod:`omnibench.cli.root`).

``omnibench export RUN --to mot|coco|cvat --out DIR [--gt]`` writes a finished run's results (and its ground
truth) in the layout the reference tools read; the logic is :mod:`omnibench.reporting.export`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

import typer

from omnibench.cli.options import overwrite_option


def register(app: typer.Typer) -> None:
    """Add ``export`` to ``app``."""
    app.command("export")(export)


def export(
    run_dir: Annotated[Path, typer.Argument(help="A finished run directory.")],
    to: Annotated[Literal["mot", "coco", "cvat"], typer.Option("--to", help="mot: TrackEval's MOTChallenge layout; "
                                                               "coco: COCO results; cvat: CVAT for video XML.")],
    out: Annotated[Path, typer.Option("--out", help="Export folder (docs/metrics.md, Exporting to TrackEval).")],
    gt: Annotated[bool, typer.Option("--gt", help="Also write each clip's ground truth.")] = False,
    overwrite: Annotated[bool, overwrite_option("a non-empty --out folder")] = False,
) -> None:
    """Export a run's tracks or detections (and with --gt its ground truth) for TrackEval, pycocotools or CVAT.

    A non-empty --out folder is refused unless --overwrite; the run's own files are refused always.
    """
    from omnibench.outputs import OutputTarget, claim_outputs
    from omnibench.reporting.export import export_run
    from omnibench.rundir import require_finished

    require_finished(run_dir)
    claim_outputs((OutputTarget(out, "the export", "folder"),), inputs=(run_dir,), overwrite=overwrite)
    written = export_run(run_dir, out, to, gt=gt)
    typer.echo(f"{out}: {len(written)} files ({to}{', with ground truth' if gt else ''})")
