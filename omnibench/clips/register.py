"""Register a foreign annotated clip: write the manifest that ``run`` and ``evaluate`` open (``omnibench clips add``).

The annotation is read with the given frames exactly as the manifest will read it (format
detected, frame count and size checked against the annotation), so a manifest is only written
for a clip that opens. Paths in the manifest are relative to the manifest's folder, or under
``${OMNIBENCH_DATA}`` when the annotation lies below that data root. When the annotation or the frames lie
outside both, the files were named on the command line: the manifest says ``allow_outside: true``
(:mod:`omnibench.clips.formats.paths`) and the clip carries a warning saying so.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import yaml

from omnibench import storage
from omnibench.clips.camera import calibration_for, geometry_for
from omnibench.clips.classes import ClassMap
from omnibench.clips.formats.options import ReadOptions, relative_path
from omnibench.clips.formats.paths import DATA_ROOT, data_root
from omnibench.clips.groundtruth import DuplicateIds
from omnibench.clips.limits import MAX_FRAME_INDEX
from omnibench.clips.loader import FORMATS, detect_format, numbering, open_clip
from omnibench.clips.model import Clip, ClipInfo, Projection
from omnibench.containment import escapes
from omnibench.errors import OmnibenchError

__all__ = ["DATA_ROOT", "Intake", "add_clip", "camera_block", "check_camera", "parse_class_map", "parse_frame_range"]


def parse_class_map(pairs: list[str]) -> dict[str, str | None]:
    """``LABEL=CLASS`` items (``CLASS`` ``null`` or empty = not an object) as a class map.

    An item may hold several pairs separated by spaces or commas (``--class-map "car=vehicle person=pedestrian"``).

    Raises
    ------
    OmnibenchError
        ``--class-map`` for an item without ``=`` or with a class that is not canonical.
    """
    mapping: dict[str, str | None] = {}
    for item in (part for pair in pairs for part in (re.split(r"[\s,]+", pair.strip()) if pair.strip() else [pair])):
        label, sep, cls = item.partition("=")
        if not sep or not label.strip():
            raise OmnibenchError("--class-map", f"expected LABEL=CLASS, got {item!r}")
        mapping[label.strip()] = None if cls.strip() in ("", "null", "~") else cls.strip()
    ClassMap(mapping, "--class-map")
    return mapping


@dataclass(frozen=True)
class Intake:
    """How ``clips add`` reads the frames and the annotation of a foreign clip besides its format.

    Parameters
    ----------
    frame_range : tuple of int, optional
        ``(first, last)``, 1-based inclusive: the frames scored (manifest ``frame_range``).
    frame_numbers : {"sequence", "names"}
        Whether the images are frames 1, 2, ... or carry their frame numbers in their names (a sampled set).
    frame_step : int
        The step of the file numbers of a sampled set (more than 1 takes the numbers from the names).
    id_key : str, optional
        COCO: the annotation key holding the track id.
    camera : mapping
        The camera block (:mod:`omnibench.clips.camera`), checked on opening as a manifest's is.
    """

    frame_range: tuple[int, int] | None = None
    frame_numbers: Literal["sequence", "names"] = "sequence"
    frame_step: int = 1
    id_key: str | None = None
    camera: Mapping[str, Any] = field(default_factory=dict)


def parse_frame_range(text: str) -> tuple[int, int]:
    """``FIRST-LAST`` (1-based inclusive, as ``clips inspect`` shows frames) as ``(first, last)``.

    Raises
    ------
    OmnibenchError
        ``--frame-range`` for another form, a frame below 1 or past 2**31, or a first frame after the last.
    """
    m = re.fullmatch(r"\s*(\d{1,10})\s*[-:]\s*(\d{1,10})\s*", text)
    if not m:
        raise OmnibenchError("--frame-range", f"expected FIRST-LAST (1-based, inclusive) such as 1-9, got {text!r}")
    first, last = int(m.group(1)), int(m.group(2))
    if not 1 <= first <= last <= MAX_FRAME_INDEX + 1:
        raise OmnibenchError("--frame-range", f"expected 1 <= FIRST <= LAST <= {MAX_FRAME_INDEX + 1}, got {text}")
    return first, last


def add_clip(annotation: str | Path, frames: str | Path, out: str | Path, *, fps: float | None = None,
             format: str | None = None, class_map: dict[str, str | None] | None = None,
             projection: Projection = "perspective", clip_id: str | None = None,
             exhaustive: bool | None = None, duplicate_ids: DuplicateIds = "error",
             intake: Intake | None = None) -> tuple[Path, Clip]:
    """Check a foreign clip and write its manifest.

    Parameters
    ----------
    annotation : str or Path
        Annotation file (MOT ``gt.txt``, COCO ``.json``, CVAT or DETRAC ``.xml``) or dataset folder.
    frames : str or Path
        Video file or image folder.
    out : str or Path
        The manifest YAML to write.
    fps : float, optional
        Frame rate (image folders have none).
    format : str, optional
        One of :data:`~omnibench.clips.loader.FORMATS` except ``native`` (default: detected).
    class_map : dict, optional
        Dataset label -> canonical class (default: the format's own map).
    projection : {"dual_fisheye", "equirect", "perspective"}
        Geometry of the frames.
    clip_id : str, optional
        Clip id (default: what the annotation says, else its name).
    exhaustive : bool, optional
        Whether every mover is annotated (default: the format's default, True).
    duplicate_ids : {"error", "drop"}
        A track id twice in one frame: refused, or its rows taken out of scoring with a warning
        (:class:`~omnibench.clips.groundtruth.GroundTruthBuilder`); written into the manifest.
    intake : Intake, optional
        Frame range, sampled-frame numbering, COCO id key and camera block; each written into the manifest
        when it is not the default.

    Returns
    -------
    (Path, Clip)
        The manifest written and the clip it opens.

    Raises
    ------
    OmnibenchError
        For a missing annotation or frames, a native clip (it needs no manifest), an unknown
        format, image frames without a frame rate (``fps`` not given and none recorded: never assumed here), a
        camera block the clip's camera model refuses, or anything the reader refuses (frame count or size
        differing from the annotation).
    """
    intake = intake or Intake()
    annotation, frames, out = Path(annotation), Path(frames), Path(out)
    for path, what in ((annotation, "annotation"), (frames, "frames")):
        if not path.exists():
            raise OmnibenchError(str(path), f"{what} not found")
    fmt = format or detect_format(annotation)
    if fmt == "native" or fmt not in FORMATS:
        raise OmnibenchError(str(annotation), "a native clip needs no manifest (give its path in a config)"
                             if fmt == "native" else f"unknown format {fmt!r} (choose from "
                             f"{', '.join(f for f in FORMATS if f != 'native')})")
    first_last = intake.frame_range
    options = ReadOptions(clip_id=clip_id, frames=frames, fps=fps, projection=projection,
                          class_map=ClassMap(class_map, "--class-map") if class_map else None, exhaustive=exhaustive,
                          duplicate_ids=duplicate_ids, camera=dict(intake.camera),
                          frame_range=(first_last[0] - 1, first_last[1]) if first_last else None,
                          numbering=numbering(intake.frame_numbers, intake.frame_step), id_key=intake.id_key,
                          default_fps=None)
    clip = open_clip(annotation, format=fmt, options=options)
    info = clip.info
    check_camera(info)
    base = annotation.parent.resolve()
    manifest: dict[str, Any] = {
        "manifest_version": 1, "id": info.clip_id,
        "description": f"{fmt} annotation {annotation.name}: {info.num_frames} frames {info.frame_size[0]}x"
                       f"{info.frame_size[1]} at {info.fps:g} fps",
        "data_source": f"{annotation.resolve()} with frames {frames.resolve()} (registered by omnibench clips add)",
        "format": fmt, "path": _location(base, out.parent.resolve()), "annotation": annotation.name,
        "frames": relative_path(frames.resolve(), base), "projection": info.projection,
        "frame_size": list(info.frame_size), "fps": fps, "camera": dict(intake.camera), "class_map": class_map or {},
        "exhaustive": info.exhaustive, "duplicate_ids": duplicate_ids,
    }
    if first_last:
        manifest["frame_range"] = list(first_last)
    if intake.frame_numbers != "sequence":
        manifest["frame_numbers"] = intake.frame_numbers
    if intake.frame_step != 1:
        manifest["frame_step"] = intake.frame_step
    if intake.id_key is not None:
        manifest["id_key"] = intake.id_key
    root = data_root()
    roots = [out.parent.resolve(), *([root.resolve()] if root is not None else [])]
    outside = [str(p) for p in (base, frames.resolve()) if escapes(p, roots)]
    if outside:
        manifest["allow_outside"] = True
        clip = replace(clip, warnings=(*clip.warnings, f"{', '.join(outside)} lie outside the manifest's folder and "
                                       "the data root; the manifest allows it (allow_outside: true)"))
    text = yaml.safe_dump(manifest, sort_keys=False, allow_unicode=True)
    return storage.write_text(out, text), clip


#: The camera options of ``clips add`` and the key each sets in a single fisheye's block (``docs/fisheye.md``).
_FISHEYE_FLAGS = {"--lens": "model", "--fov": "theta_max_deg", "--tilt": "tilt_deg"}


def camera_block(base: Mapping[str, Any], projection: Projection, *, lens: str | None = None,
                 fov: float | None = None, height: float | None = None, tilt: float | None = None) -> dict[str, Any]:
    """The camera block of ``clips add``: ``base`` (``--camera FILE``, may be empty) with the options applied.

    ``--height`` sets ``height_m``; ``--lens`` (a fisheye model), ``--fov`` (the full field of view, so the
    block's ``theta_max_deg`` is half of it) and ``--tilt`` describe one downward fisheye lens (a ``fisheye``
    block of a ``perspective`` clip, :mod:`omnibench.clips.camera`); ``--tilt`` alone on a clip whose block has a
    ``perspective`` calibration sets its ``tilt_deg``.

    Raises
    ------
    OmnibenchError
        Naming the option, for a fisheye option on a 360-degree clip.
    """
    block = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in base.items()}
    if height is not None:
        block["height_m"] = height
    given = {flag: value for flag, value in (("--lens", lens), ("--fov", fov), ("--tilt", tilt)) if value is not None}
    if not given:
        return block
    if projection != "perspective":
        flag = next(iter(given))
        raise OmnibenchError(flag, f"describes one fisheye lens of a perspective clip, not a {projection} clip (give "
                             "its lens in --camera FILE)")
    if set(given) == {"--tilt"} and isinstance(block.get("perspective"), Mapping) and "fisheye" not in block:
        block["perspective"]["tilt_deg"] = tilt
        return block
    fisheye = block.setdefault("fisheye", {})
    if not isinstance(fisheye, dict):
        raise OmnibenchError("--camera", "camera.fisheye must be a mapping")
    for flag, value in given.items():
        fisheye[_FISHEYE_FLAGS[flag]] = value / 2.0 if flag == "--fov" else value
    return block


def check_camera(info: ClipInfo) -> None:
    """Build the clip's camera model as a run does (``geometry_for``; a dual-fisheye lens block through
    ``calibration_for``), so a bad block fails here, naming its key."""
    geometry_for(info, info.ref_size)
    if info.projection == "dual_fisheye" and "lens" in info.camera:
        calibration_for(info)


def _location(folder: Path, manifest_dir: Path) -> str:
    """``folder`` as ``${OMNIBENCH_DATA}/...`` when under the data root, else relative to the manifest's folder."""
    root = data_root()
    if root is not None:
        try:
            inside = folder.relative_to(root.resolve())
        except ValueError:
            pass
        else:
            return f"${{{DATA_ROOT}}}/{inside.as_posix()}" if inside.parts else f"${{{DATA_ROOT}}}"
    return relative_path(folder, manifest_dir)
