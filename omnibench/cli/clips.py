"""The ``omnibench clips`` command group (registered on the app by :mod:`omnibench.cli.root`).

``omnibench clips inspect PATH_OR_MANIFEST [--format F]``,
``omnibench clips convert SRC DST --to FORMAT [--format F] [--overwrite]`` and
``omnibench clips add ANNOTATION --frames DIR_OR_VIDEO --out MANIFEST [--overwrite] [...]``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal, TypeVar

import typer

from omnibench.cli.options import overwrite_option
from omnibench.clips.choices import FORMAT_NAMES, TARGET_NAMES, listed
from omnibench.clips.limits import MAX_CLIP_FPS, MAX_CLIP_FRAMES, check_clip_id, check_fps
from omnibench.errors import OmnibenchError

if TYPE_CHECKING:
    from omnibench.clips.choices import Projection
    from omnibench.clips.groundtruth import DuplicateIds

#: A named choice of an option (a ``Literal`` string).
C = TypeVar("C", bound=str)

#: The formats ``clips add`` registers (a native clip needs no manifest).
ADD_FORMATS: tuple[str, ...] = tuple(f for f in FORMAT_NAMES if f != "native")
#: How an image folder is numbered (``--frame-numbers``).
FrameNumbers = Literal["sequence", "names"]

clips_app = typer.Typer(name="clips", help="Inspect and convert annotated clips.", no_args_is_help=True)


@clips_app.command("inspect")
def inspect_clip(
    path: Annotated[str, typer.Argument(help="Annotation file, dataset folder, or manifest YAML.")],
    format: Annotated[str | None, typer.Option("--format", help=f"{listed(FORMAT_NAMES)} (default: detect).")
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
    to: Annotated[str, typer.Option("--to", help=f"Target format: {listed(TARGET_NAMES)}.")],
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
    more_pairs: Annotated[list[str] | None, typer.Argument(
        metavar="LABEL=CLASS", help="Further --class-map pairs (--class-map a=b c=d).", show_default=False)
                          ] = None,
    fps: Annotated[float | None, typer.Option("--fps", min=0.001, max=MAX_CLIP_FPS, help=(
        "Frame rate; required for image frames unless the annotation records one (never assumed)."))] = None,
    format: Annotated[str | None, typer.Option("--format", help=f"{listed(ADD_FORMATS)} (default: detect).")
                      ] = None,
    class_map: Annotated[list[str] | None, typer.Option(
        "--class-map", help="LABEL=CLASS pairs (several after one flag, or the flag repeated; CLASS null = not an "
                            "object); default: the format's map.")] = None,
    projection: Annotated[str, typer.Option("--projection", help="Frame geometry: perspective, equirect (x wraps at the width) or dual_fisheye.")
                          ] = "perspective",
    clip_id: Annotated[str | None, typer.Option("--id", help="Clip id (default: from the annotation).")] = None,
    exhaustive: Annotated[bool | None, typer.Option(
        "--exhaustive/--not-exhaustive", help="Whether every mover is annotated (default: yes).")] = None,
    duplicate_ids: Annotated[str, typer.Option(
        "--duplicate-ids", help="A track id twice in one frame: error, or drop its rows from scoring with a warning.")
                             ] = "error",
    frame_range: Annotated[str | None, typer.Option(
        "--frame-range", help="FIRST-LAST (1-based, inclusive): score only these frames; annotation rows outside "
                              "are not read (an annotation longer than its frames).")] = None,
    frame_step: Annotated[int, typer.Option(
        "--frame-step", min=1, max=MAX_CLIP_FRAMES, help="A sampled image set numbered this far apart "
                                                          "(frame1000, frame1010: 10); frame numbers from the names.")
                          ] = 1,
    frame_numbers: Annotated[str, typer.Option(
        "--frame-numbers", help="sequence (images are frames 1, 2, ...) or names (frame numbers are the numbers "
                                "in the file names, any step).")] = "sequence",
    id_key: Annotated[str | None, typer.Option(
        "--id-key", help="COCO: the annotation key holding the track id (e.g. person_id).")] = None,
    camera: Annotated[str | None, typer.Option(
        "--camera", help="YAML or JSON file holding the camera block (docs/fisheye.md); the options below "
                         "override it.")] = None,
    height: Annotated[float | None, typer.Option("--height", help="Camera height above the road, metres.")] = None,
    lens: Annotated[str | None, typer.Option("--lens", help="One downward fisheye lens: equidistant, equisolid, "
                                                             "stereographic, orthographic.")] = None,
    fov: Annotated[float | None, typer.Option("--fov", help="Fisheye lens: full field of view, degrees.")] = None,
    tilt: Annotated[float | None, typer.Option("--tilt", help="Fisheye lens tilt (0 = straight down), degrees.")
                    ] = None,
    overwrite: Annotated[bool, overwrite_option("an existing --out file")] = False,
) -> None:
    """Check a foreign clip (format, frame count and size) and write a manifest that run and evaluate accept.

    An existing --out file is refused unless --overwrite; the annotation and the frames are refused always.
    Frame ranges, sampled image sets, id keys and camera options: docs/formats.md and docs/fisheye.md.
    """
    from omnibench.clips.register import Intake, add_clip, camera_block, parse_class_map, parse_frame_range
    from omnibench.outputs import claim_output

    if fps is not None:
        check_fps(fps, "--fps")
    if clip_id is not None:
        check_clip_id(clip_id, "--id")
    extra = more_pairs or []
    if extra and (not class_map or any("=" not in p for p in extra)):
        bad = next((p for p in extra if "=" not in p), extra[0])
        raise OmnibenchError(bad, "unexpected extra argument (only LABEL=CLASS pairs may follow --class-map)")
    pairs = [*(class_map or []), *extra]
    kind: Projection = _one_of(projection, ("perspective", "equirect", "dual_fisheye"), "--projection")
    duplicates: DuplicateIds = _one_of(duplicate_ids, ("error", "drop"), "--duplicate-ids")
    numbers: FrameNumbers = _one_of(frame_numbers, ("sequence", "names"), "--frame-numbers")
    block = camera_block(_camera_file(camera) if camera else {}, kind, lens=lens, fov=fov, height=height, tilt=tilt)
    intake = Intake(frame_range=parse_frame_range(frame_range) if frame_range is not None else None,
                    frame_numbers=numbers, frame_step=frame_step, id_key=id_key, camera=block)
    claim_output(out, "the manifest", inputs=(annotation, frames, *([camera] if camera else [])), overwrite=overwrite)
    written, clip = add_clip(annotation, frames, out, fps=fps, format=format,
                             class_map=parse_class_map(pairs) if pairs else None, projection=kind,
                             clip_id=clip_id, exhaustive=exhaustive, duplicate_ids=duplicates, intake=intake)
    for line in clip.warnings:
        typer.echo(f"warning: {line}", err=True)
    info = clip.info
    start, stop = info.scored_range
    typer.echo(f"{written}: clip {info.clip_id} ({info.num_frames} frames {info.frame_size[0]}x{info.frame_size[1]} "
               f"at {info.fps:g} fps; scored {stop - start} frames, {start + 1}-{stop})")


def _camera_file(path: str) -> dict[str, Any]:
    """The camera block of ``--camera FILE`` (a YAML or JSON mapping, optionally under a ``camera`` key)."""
    from omnibench import storage

    doc = storage.read_yaml(Path(path), "camera file")
    if isinstance(doc, dict) and set(doc) == {"camera"}:
        doc = doc["camera"]
    if not isinstance(doc, dict):
        raise OmnibenchError(path, "a camera file must hold a mapping (height_m, fisheye, perspective, lens ...)")
    return doc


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
