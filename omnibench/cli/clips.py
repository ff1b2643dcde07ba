"""The ``omnibench clips`` command group (registered on the app by :mod:`omnibench.cli.root`).

``omnibench clips inspect PATH_OR_MANIFEST [--format F]``,
``omnibench clips convert SRC DST --to FORMAT [--format F]`` and
``omnibench clips add ANNOTATION --frames DIR_OR_VIDEO --out MANIFEST [...]``.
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
    """Print frames, size, fps, evaluated range, objects per class and distance bin, seam-crossing boxes.

    The reader's warnings (``Clip.warnings``) go to stderr first, one ``warning:`` line each.
    """
    from omnibench.clips.loader import open_clip
    from omnibench.clips.summary import describe, summarize

    clip = open_clip(path, format=format)
    for line in clip.warnings:
        typer.echo(f"warning: {line}", err=True)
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


@clips_app.command("add")
def add(
    annotation: Annotated[str, typer.Argument(help="Annotation file (gt.txt, COCO .json, CVAT/DETRAC .xml) or folder.")],
    frames: Annotated[str, typer.Option("--frames", help="Video file or image folder of the clip.")],
    out: Annotated[str, typer.Option("--out", help="Manifest YAML to write.")],
    fps: Annotated[float | None, typer.Option("--fps", min=0.001, help="Frame rate (image folders have none).")
                   ] = None,
    format: Annotated[str | None, typer.Option("--format", help="mot, cdnet, coco, cvat or detrac (default: detect).")
                      ] = None,
    class_map: Annotated[list[str] | None, typer.Option(
        "--class-map", help="LABEL=CLASS (repeatable; CLASS null = not an object); default: the format's map.")] = None,
    projection: Annotated[str, typer.Option("--projection", help="perspective, equirect or dual_fisheye.")
                          ] = "perspective",
    clip_id: Annotated[str | None, typer.Option("--id", help="Clip id (default: from the annotation).")] = None,
    exhaustive: Annotated[bool | None, typer.Option(
        "--exhaustive/--not-exhaustive", help="Whether every mover is annotated (default: yes).")] = None,
    duplicate_ids: Annotated[str, typer.Option(
        "--duplicate-ids", help="A track id twice in one frame: error, or drop its rows from scoring with a warning.")
                             ] = "error",
) -> None:
    """Check a foreign clip (format, frame count and size) and write a manifest that run and evaluate accept."""
    from omnibench.clips.register import add_clip, parse_class_map
    from omnibench.errors import OmnibenchError

    if projection not in ("perspective", "equirect", "dual_fisheye"):
        raise OmnibenchError("--projection", f"{projection!r} is not perspective, equirect or dual_fisheye")
    if duplicate_ids not in ("error", "drop"):
        raise OmnibenchError("--duplicate-ids", f"{duplicate_ids!r} is not error or drop")
    written, clip = add_clip(annotation, frames, out, fps=fps, format=format,
                             class_map=parse_class_map(class_map) if class_map else None, projection=projection,
                             clip_id=clip_id, exhaustive=exhaustive, duplicate_ids=duplicate_ids)
    for line in clip.warnings:
        typer.echo(f"warning: {line}", err=True)
    info = clip.info
    typer.echo(f"{written}: clip {info.clip_id} ({info.num_frames} frames {info.frame_size[0]}x{info.frame_size[1]} "
               f"at {info.fps:g} fps)")


def register(app: typer.Typer) -> None:
    """Add the ``clips`` group to ``app``."""
    app.add_typer(clips_app, name="clips")
