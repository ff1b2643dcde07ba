"""The synthetic-clip commands (registered on the app by :mod:`omnibench.cli.root`).

* ``omnibench generate PRESET_OR_SCENE.yaml --out DIR [--seed S] [--seconds T] [--fps F] [--size WxH] [--summary]
  [--rig dual_fisheye|fisheye] [--height M] [--tilt DEG] [--lens MODEL] [--fov DEG] [--overwrite]``
* ``omnibench generate-sheet --out sheet.png [--preset NAME ...] [--seed S] [--seconds T] [--frames N] [--size WxH]
  [--overwrite]``
* ``omnibench generate-summary CLIP.omnibench.json | PRESET:SEED ...`` (objects per class and 5 m bin)
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from omnibench.cli.options import overwrite_option
from omnibench.clips.limits import MAX_SEED
from omnibench.errors import OmnibenchError

if TYPE_CHECKING:
    from omnibench.clips.synth.spec import SceneSpec

_SIZE = re.compile(r"^(\d+)x(\d+)$")
#: Most frames per preset of a contact sheet (each is a tile of the PNG).
MAX_SHEET_FRAMES = 32


def _parse_size(text: str, where: str = "--size") -> tuple[int, int]:
    m = _SIZE.match(text.strip())
    if not m:
        raise OmnibenchError(where, f"expected WxH (for example 1280x640), got {text!r}")
    from omnibench.config import check_size

    try:
        return check_size(f"{m.group(1)}x{m.group(2)}")
    except ValueError as exc:
        raise OmnibenchError(where, str(exc)) from None


def _check_bounds(seconds: float | None, fps: float | None) -> None:
    """Refuse a clip length or frame rate past the config's bounds (``inf`` and ``nan`` included)."""
    from omnibench.config import MAX_FPS, MAX_SECONDS

    if seconds is not None and not 0 < seconds <= MAX_SECONDS:
        raise OmnibenchError("--seconds", f"must be in (0, {MAX_SECONDS:g}], got {seconds}")
    if fps is not None and not 0 < fps <= MAX_FPS:
        raise OmnibenchError("--fps", f"must be in (0, {MAX_FPS:g}], got {fps}")


def with_rig(spec: SceneSpec, rig: str | None, height: float | None, tilt: float | None, lens: str | None,
             fov: float | None) -> SceneSpec:
    """The scene with the ``--rig`` and fisheye-lens options applied.

    ``--rig fisheye`` gives the scene the default fisheye rig unless it already has one,
    ``--rig dual_fisheye`` removes it; ``--height``, ``--tilt``, ``--lens`` and ``--fov``
    change the fisheye rig and are refused for the THETA.

    Raises
    ------
    OmnibenchError
        An unknown rig, a lens option without the fisheye rig, or an invalid value.
    """
    if rig not in (None, "dual_fisheye", "fisheye"):
        raise OmnibenchError("--rig", f"must be dual_fisheye or fisheye, got {rig!r}")
    current = spec.rig.model_dump(mode="json") if spec.rig is not None else None
    if rig == "fisheye" and current is None:
        current = {}
    elif rig == "dual_fisheye":
        current = None
    flags = {"height_m": "--height", "tilt_deg": "--tilt", "model": "--lens", "fov_deg": "--fov"}
    options = {"height_m": height, "tilt_deg": tilt, "model": lens, "fov_deg": fov}
    given = {k: v for k, v in options.items() if v is not None}
    if given and current is None:
        raise OmnibenchError(flags[next(iter(given))], "applies to the fisheye rig only (add --rig fisheye)")
    if rig is None and not given:
        return spec
    try:
        return spec.with_overrides(rig=None if current is None else {**current, **given})
    except OmnibenchError as exc:
        key = exc.where.rsplit(".", 1)[-1]
        raise OmnibenchError(flags.get(key, exc.where), exc.what) from None


def generate(
    scene: Annotated[str, typer.Argument(help="Preset name (omnibench list presets) or scene YAML file.")],
    out: Annotated[Path, typer.Option("--out", help="Output folder of the clip.")],
    seed: Annotated[int, typer.Option("--seed", min=0, max=MAX_SEED, help="Seed of every random choice.")] = 0,
    seconds: Annotated[float | None, typer.Option("--seconds", help="Clip length, seconds (default: the scene's).")] = None,
    fps: Annotated[float | None, typer.Option("--fps", help="Frame rate, frames per second (default: the scene's).")] = None,
    size: Annotated[str | None, typer.Option("--size", help="Dual-fisheye and ERP reference size WxH "
                                             "in pixels (the fisheye frame with --rig fisheye; default: the scene's).")] = None,
    summary: Annotated[bool, typer.Option("--summary", help="Also print the objects per class and 5 m distance bin.")] = False,
    rig: Annotated[str | None, typer.Option("--rig", help="dual_fisheye (the THETA, default) or fisheye "
                                            "(one downward lens).")] = None,
    height: Annotated[float | None, typer.Option("--height", help="Fisheye rig: pole height, metres (default: 8).")] = None,
    tilt: Annotated[float | None, typer.Option("--tilt", help="Fisheye rig: tilt, degrees (0 = straight down, the default).")] = None,
    lens: Annotated[str | None, typer.Option("--lens", help="Fisheye rig: equidistant, equisolid, stereographic "
                                             "or orthographic (default: equidistant).")] = None,
    fov: Annotated[float | None, typer.Option("--fov", help="Fisheye rig: full field of view, degrees (default: 180).")] = None,
    overwrite: Annotated[bool, overwrite_option("the clip files of a non-empty --out folder (clip.omnibench.json, "
                                                "its sidecars, frames.*, labels/NNNNNN.png; other files are kept)")
                         ] = False,
) -> None:
    """Render a synthetic intersection clip (THETA dual-fisheye or one downward fisheye): frames, annotations, labels.

    --out must be a new or empty folder unless --overwrite; a folder holding the scene file is refused always.
    """
    from rich.progress import Progress

    from omnibench.clips.formats.native import read_native
    from omnibench.clips.synth.generate import generate_clip, resolve_scene
    from omnibench.clips.synth.presets import scene_for
    from omnibench.clips.synth.summary import density, format_density, format_summary, summarise
    from omnibench.outputs import claim_output

    if seconds is not None and seconds <= 0:
        raise OmnibenchError("--seconds", f"must be positive, got {seconds}")
    if fps is not None and fps <= 0:
        raise OmnibenchError("--fps", f"must be positive, got {fps}")
    _check_bounds(seconds, fps)
    spec = resolve_scene(with_rig(scene_for(scene), rig, height, tilt, lens, fov), seconds, fps,
                         None if size is None else _parse_size(size))
    claim_output(out, "the clip", kind="folder", inputs=(Path(scene),), overwrite=overwrite)
    total = max(1, int(round(spec.seconds * spec.fps)))
    with Progress(transient=True) as bar:
        task = bar.add_task(f"{spec.name} seed {seed}", total=total)
        path = generate_clip(spec, out, seed, progress=lambda done: bar.update(task, completed=done))
    typer.echo(f"{path}: {total} frames")
    if summary:
        clip = read_native(path)
        typer.echo(format_summary(summarise(clip.ground_truth)))
        typer.echo(format_density(density(clip.ground_truth, clip.info.num_frames, clip.info.fps)))
        if clip.frame_conditions is not None:
            c = clip.frame_conditions
            typer.echo(f"lighting events: {int(c.lighting_event.sum())} of {len(c)} frames "
                       f"(light change over {c.window_frames} frames > {c.threshold:g}; "
                       f"largest {float(c.light_change.max()):.4f})")


def generate_sheet(
    out: Annotated[Path, typer.Option("--out", help="PNG file to write.")],
    preset: Annotated[list[str] | None, typer.Option("--preset", help="Preset or scene file (repeat; default: all).")] = None,
    seed: Annotated[int, typer.Option("--seed", min=0, max=MAX_SEED, help="Seed of every scene.")] = 1,
    seconds: Annotated[float, typer.Option("--seconds", help="Seconds of each scene to sample the frames from.")] = 4.0,
    frames: Annotated[int, typer.Option("--frames", min=1, max=MAX_SHEET_FRAMES, help="Frames per preset.")] = 2,
    size: Annotated[str, typer.Option("--size", help="Tile size WxH in pixels (dual-fisheye and ERP).")] = "640x320",
    overwrite: Annotated[bool, overwrite_option("an existing --out file")] = False,
) -> None:
    """Render a contact sheet of a few frames of each preset (dual-fisheye and ERP with GT boxes).

    An existing --out file is refused unless --overwrite; a scene file given as --preset is refused always.
    """
    from omnibench.clips.synth.sheet import contact_sheet
    from omnibench.outputs import claim_output

    if seconds <= 0:
        raise OmnibenchError("--seconds", f"must be positive, got {seconds}")
    _check_bounds(seconds, None)
    claim_output(out, "the contact sheet", inputs=[Path(p) for p in preset or ()], overwrite=overwrite)
    path = contact_sheet(out, preset, seed=seed, seconds=seconds, frames=frames, size=_parse_size(size))
    typer.echo(str(path))


def generate_summary(
    clips: Annotated[list[str], typer.Argument(
        help="Annotation files (clip.omnibench.json) or PRESET_OR_SCENE:SEED (ground truth computed without frames).")],
    seconds: Annotated[float | None, typer.Option("--seconds", help="Length of the PRESET:SEED items, seconds (default: the scene's).")] = None,
) -> None:
    """Print distinct objects per class and 5 m distance bin, summed over clips or scenes."""
    from omnibench.clips.formats.native import read_native
    from omnibench.clips.synth.generate import scene_ground_truth
    from omnibench.clips.synth.presets import scene_for
    from omnibench.clips.synth.summary import add_summaries, format_summary, summarise

    _check_bounds(seconds, None)
    parts = []
    for item in clips:
        if item.endswith(".json"):
            parts.append(summarise(read_native(item).ground_truth))
            continue
        name, _, seed = item.rpartition(":")
        if not name or not (seed.isascii() and seed.isdigit()):
            raise OmnibenchError(item, "expected an annotation file or PRESET_OR_SCENE:SEED (for example sunny:1)")
        if len(seed.lstrip("0")) > 10 or int(seed) > MAX_SEED:
            raise OmnibenchError(item, f"seed {seed} is past the largest seed {MAX_SEED}")
        parts.append(summarise(scene_ground_truth(scene_for(name), int(seed), seconds=seconds)))
    typer.echo(format_summary(add_summaries(parts)))


def register(app: typer.Typer) -> None:
    """Add ``generate``, ``generate-sheet`` and ``generate-summary`` to ``app``."""
    app.command("generate")(generate)
    app.command("generate-sheet")(generate_sheet)
    app.command("generate-summary")(generate_summary)
