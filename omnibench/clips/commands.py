"""CLI commands of this package (registered on the main app by ``omnibench.cli``).

``omnibench clips inspect PATH_OR_MANIFEST [--format F]`` and
``omnibench clips convert SRC DST --to FORMAT [--format F]`` (issue 5 "CLI").
"""

from __future__ import annotations

from typing import Annotated

import typer

clips_app = typer.Typer(name="clips", help="Inspect and convert annotated clips.", no_args_is_help=True)


@clips_app.command("inspect")
def inspect_clip(
    path: Annotated[str, typer.Argument(help="Annotation file, dataset folder, or manifest YAML.")],
    format: Annotated[str | None, typer.Option("--format", help="native, mot, cdnet, coco, cvat, yolo or voc (default: detect).")
                      ] = None,
) -> None:
    """Print frames, size, fps, evaluated range, objects per class and distance bin, seam-crossing boxes."""
    from omnibench.clips.loader import open_clip
    from omnibench.clips.summary import describe, summarize

    clip = open_clip(path, format=format)
    for line in describe(clip, summarize(clip)):
        typer.echo(line)


@clips_app.command("convert")
def convert(
    src: Annotated[str, typer.Argument(help="Source annotation file, dataset folder, or manifest YAML.")],
    dst: Annotated[str, typer.Argument(help="Destination file (native/coco/cvat) or folder (mot/yolo/voc).")],
    to: Annotated[str, typer.Option("--to", help="Target format: native, mot, coco, cvat, yolo or voc.")],
    format: Annotated[str | None, typer.Option("--format", help="Source format (default: detect).")] = None,
) -> None:
    """Convert a clip's annotation to another format (frames are referenced, not copied)."""
    from omnibench.clips.convert import convert_clip
    from omnibench.clips.loader import open_clip

    clip = open_clip(src, format=format)
    written = convert_clip(clip, dst, to)
    typer.echo(f"{src} -> {written} ({to})")


def register(app: typer.Typer) -> None:
    """Add this package's commands to ``app``."""
    app.add_typer(clips_app, name="clips")
