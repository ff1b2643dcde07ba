"""The ``omnibench clips`` command group (registered on the app by :mod:`omnibench.cli.root`).

``omnibench clips inspect PATH_OR_MANIFEST [--format F]``,
``omnibench clips convert SRC DST --to FORMAT [--format F] [--overwrite]`` and
``omnibench clips add ANNOTATION --frames DIR_OR_VIDEO --out MANIFEST [--overwrite] [...]``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, TypeVar

import typer

from omnibench.cli.options import overwrite_option
from omnibench.clips.limits import MAX_CLIP_FPS, check_clip_id, check_fps
from omnibench.errors import OmnibenchError

if TYPE_CHECKING:
    from omnibench.clips.choices import Projection
    from omnibench.clips.groundtruth import DuplicateIds

#: A named choice of an option (a ``Literal`` string).
C = TypeVar("C", bound=str)

clips_app = typer.Typer(name="clips", help="Inspect and convert annotated clips.", no_args_is_help=True)


@clips_app.command("inspect")
def inspect_clip(
    path: Annotated[str, typer.Argument(help="Annotation file, dataset folder, or manifest YAML.")],
    format: Annotated[str | None, typer.Option("--format", help="native, mot, cdnet, coco, cvat, yolo or voc (default: detect).")
                      ] = None,
    allow_outside: Annotated[bool, typer.Option(
        "--allow-outside", help="Read paths the clip's files name outside its folder and the data root too.")] = False,
) -> None:
    """Print frames, size, fps, evaluated range, objects per class and distance bin, seam-crossing boxes.

    The reader's warnings go to stderr first, one 'warning:' line each; among them the
    paths read outside the clip's folder and the data root, when allowed (docs/formats.md).
    """
    from omnibench.clips.loader import open_clip
    from omnibench.clips.summary import describe, summarize

    clip = open_clip(path, format=format, allow_outside=allow_outside)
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
    overwrite: Annotated[bool, overwrite_option("what it writes when that exists (native: the annotation, its "
                                                "sidecars and labels/; MOT: gt/gt.txt and seqinfo.ini; YOLO: "
                                                "labels/ and data.yaml; VOC: Annotations/; COCO, CVAT: the file)")
                         ] = False,
    allow_outside: Annotated[bool, typer.Option(
        "--allow-outside", help="Read paths the source names outside its folder and the data root too.")] = False,
) -> None:
    """Convert a clip's annotation to another format (frames are referenced, not copied).

    An existing file or non-empty folder it would write is refused unless --overwrite; the source's own
    files (annotation, manifest data, frames, label masks) are refused always.
    """
    from omnibench.clips.clip_files import clip_files
    from omnibench.clips.convert import convert_clip, output_targets
    from omnibench.clips.loader import open_clip
    from omnibench.outputs import claim_outputs

    clip = open_clip(src, format=format, allow_outside=allow_outside)
    claim_outputs(output_targets(clip, dst, to), inputs=clip_files(clip, src), overwrite=overwrite)
    written = convert_clip(clip, dst, to)
    typer.echo(f"{src} -> {written} ({to})")
    note = _outside_note(Path(dst), getattr(clip.open_frames, "path", None))
    if note:
        typer.echo(note)


@clips_app.command("add")
def add(
    annotation: Annotated[str, typer.Argument(help="Annotation file (gt.txt, COCO .json, CVAT/DETRAC .xml) or folder.")],
    frames: Annotated[str, typer.Option("--frames", help="Video file or image folder of the clip.")],
    out: Annotated[str, typer.Option("--out", help="Manifest YAML to write.")],
    fps: Annotated[float | None, typer.Option("--fps", min=0.001, max=MAX_CLIP_FPS,
                                              help="Frame rate (image folders have none).")] = None,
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
    overwrite: Annotated[bool, overwrite_option("an existing --out file")] = False,
) -> None:
    """Check a foreign clip (format, frame count and size) and write a manifest that run and evaluate accept.

    An existing --out file is refused unless --overwrite; the annotation and the frames are refused always.
    """
    from omnibench.clips.register import add_clip, parse_class_map
    from omnibench.outputs import claim_output

    if fps is not None:
        check_fps(fps, "--fps")
    if clip_id is not None:
        check_clip_id(clip_id, "--id")
    claim_output(out, "the manifest", inputs=(annotation, frames), overwrite=overwrite)
    kind: Projection = _one_of(projection, ("perspective", "equirect", "dual_fisheye"), "--projection")
    duplicates: DuplicateIds = _one_of(duplicate_ids, ("error", "drop"), "--duplicate-ids")
    written, clip = add_clip(annotation, frames, out, fps=fps, format=format,
                             class_map=parse_class_map(class_map) if class_map else None, projection=kind,
                             clip_id=clip_id, exhaustive=exhaustive, duplicate_ids=duplicates)
    for line in clip.warnings:
        typer.echo(f"warning: {line}", err=True)
    info = clip.info
    typer.echo(f"{written}: clip {info.clip_id} ({info.num_frames} frames {info.frame_size[0]}x{info.frame_size[1]} "
               f"at {info.fps:g} fps)")


def _outside_note(dst: Path, frames: Path | None) -> str | None:
    """The note of a converted annotation naming frames outside its folder and the data root (reading it back then
    needs the user's say: docs/formats.md)."""
    from omnibench.clips.formats.paths import data_root
    from omnibench.containment import escapes

    if frames is None:
        return None
    folder, root = (dst if dst.is_dir() else dst.parent), data_root()
    if not escapes(frames.resolve(), [folder.resolve(), *([root.resolve()] if root is not None else [])]):
        return None
    return (f"note: {dst} names frames outside its folder ({frames}); read it back with --allow-outside of clips "
            "inspect, or register it with omnibench clips add")


def _one_of(value: str, choices: tuple[C, ...], option: str) -> C:
    """``value`` as the choice it names; an error naming ``option`` and the choices when it names none."""
    for choice in choices:
        if value == choice:
            return choice
    raise OmnibenchError(option, f"{value!r} is not {', '.join(choices[:-1])} or {choices[-1]}")


def register(app: typer.Typer) -> None:
    """Add the ``clips`` group to ``app``."""
    app.add_typer(clips_app, name="clips")
