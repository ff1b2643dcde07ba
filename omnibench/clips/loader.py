"""Open a clip from any supported format, or from a clip manifest.

:func:`open_clip` auto-detects the format of a path (``docs/formats.md``):

* ``*.omnibench.json``, or a folder holding ``clip.omnibench.json`` -> ``native``;
* a folder with ``input/`` and ``groundtruth/`` -> ``cdnet``;
* a folder with ``gt/gt.txt`` or ``seqinfo.ini``, or a ``.txt`` file -> ``mot``;
* a ``.json`` file with ``images`` and ``annotations`` -> ``coco``;
* an ``.xml`` file whose root is ``<sequence>`` -> ``detrac``, another ``.xml`` file -> ``cvat``;
* a folder with ``labels/`` and ``images/``, ``classes.txt`` or ``data.yaml`` -> ``yolo``;
* a folder with ``Annotations/`` -> ``voc``;
* a ``.yaml`` / ``.yml`` file -> a clip manifest (:func:`open_manifest`).

A manifest (``annotations/*.yaml``, schema :class:`Manifest`) says what the files do not:
format, class map, projection, camera height, exhaustive flag, and where the data is under
the data root ``${OMNIBENCH_DATA}``; when the data root is unset or the data is missing,
the error says where the data comes from.

Every path a manifest or an annotation names must lie under the data root, the manifest's folder or the
dataset's own folder unless the user allows it (:mod:`omnibench.clips.formats.paths`); a clip read with paths
outside carries one warning naming them.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any, Literal

import pydantic
from pydantic import BaseModel, ConfigDict, Field, Strict, field_validator

from omnibench import storage
from omnibench.clips.choices import FORMAT_NAMES, FormatName
from omnibench.clips.classes import ClassMap
from omnibench.clips.formats.options import ReadOptions, scored_range
from omnibench.clips.formats.paths import PathRule
from omnibench.clips.formats.suffixes import NATIVE_SUFFIX
from omnibench.clips.limits import (
    MAX_CLIP_FPS,
    MAX_CLIP_FRAMES,
    MAX_FRAME_INDEX,
    MAX_ID_KEY,
    MAX_IMAGE_SIDE,
    clip_id_problem,
)
from omnibench.clips.model import Clip, ClipInput
from omnibench.clips.sources import FrameNumbering
from omnibench.containment import expand, references
from omnibench.errors import OmnibenchError, model_keys, unknown_key
from omnibench.registry import NUMBER

FORMATS: tuple[str, ...] = FORMAT_NAMES


class Manifest(BaseModel):
    """A clip manifest: one real dataset clip and the facts its files do not carry.

    Parameters
    ----------
    manifest_version : int
        Schema version (1).
    id : str
        Clip id.
    description : str
        What the clip shows.
    data_source : str
        Where the data comes from (shown when the data is missing).
    format : {"native", "mot", "cdnet", "coco", "cvat", "detrac", "yolo", "voc"}
        Annotation format.
    path : str
        Dataset folder or annotation file, usually under ``${OMNIBENCH_DATA}``; relative
        paths are taken from the manifest's folder.
    annotation : str or None
        Annotation file inside ``path`` (when ``path`` is a folder and the format's
        default file is not the one).
    frames : str or None
        Video file or image folder inside ``path``, when the format cannot find it.
    frame_pattern : str or None
        Glob or printf pattern of frame images.
    fps : float or None
        Frame rate, when the data has none (image sequences) or it must be overridden.
    projection : {"dual_fisheye", "equirect", "perspective"}
        Geometry of the frames.
    frame_size : list of int or None
        Expected ``[width, height]`` (checked on opening).
    camera : dict
        Camera block (``height_m`` when known, lens calibration); empty when unknown.
    class_map : dict
        Dataset label -> canonical class (null = not an object); empty = the format's default map.
    exhaustive : bool
        Whether every mover is annotated (false-positive metrics only then).
    min_object_area_px : int
        CDnet: smallest motion component kept as an object.
    unlabelled_frames : {"error", "empty"}
        YOLO / VOC: whether a frame without a label file is an error or has no objects.
    duplicate_ids : {"error", "drop"}
        MOT, COCO, CVAT, DETRAC: a track id that appears twice in one frame is refused
        (``error``), or every row of that id in that frame is taken out of scoring (kept as an
        ignore region) and counted in one warning (``drop``; ``docs/formats.md``).
    allow_outside : bool
        Read ``path``, ``annotation``, ``frames`` and the paths the annotation names also when they lie outside
        the data root and the manifest's folder (default: refused; :mod:`omnibench.clips.formats.paths`).
    frame_range : list of int or None
        ``[first, last]``, 1-based inclusive: the frames scored; annotation rows outside are not read (an
        annotation longer than its frames registers so).
    frame_numbers : {"sequence", "names"}
        ``sequence``: the images are frames 1, 2, ... and their file numbers are consecutive; ``names``: the
        frame numbers are the numbers in the file names (a sampled set, ``frame1000.jpg``, ``frame1010.jpg``).
    frame_step : int
        The step of the file numbers of a sampled set (checked: a gap names the missing file); more than 1 takes
        the frame numbers from the names.
    id_key : str or None
        COCO: the annotation key holding the track id (default ``track_id``, else ``instance_id``).
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    manifest_version: Literal[1] = 1
    id: str
    description: str = ""
    data_source: str
    format: FormatName
    path: str
    annotation: str | None = None
    frames: str | None = None
    frame_pattern: str | None = None
    fps: Annotated[float, Field(gt=0, le=MAX_CLIP_FPS), NUMBER] | None = None
    projection: Literal["dual_fisheye", "equirect", "perspective"]
    frame_size: list[Annotated[int, Field(ge=1, le=MAX_IMAGE_SIDE), NUMBER]] | None = Field(
        default=None, min_length=2, max_length=2)
    camera: dict[str, Any] = Field(default_factory=dict)
    class_map: dict[str, str | None] = Field(default_factory=dict)
    exhaustive: Annotated[bool, Strict()]
    min_object_area_px: Annotated[int, Field(ge=1, le=MAX_IMAGE_SIDE**2), NUMBER] = 25
    unlabelled_frames: Literal["error", "empty"] = "error"
    duplicate_ids: Literal["error", "drop"] = "error"
    allow_outside: bool = False
    frame_range: list[Annotated[int, Field(ge=1, le=MAX_FRAME_INDEX + 1), NUMBER]] | None = Field(
        default=None, min_length=2, max_length=2)
    frame_numbers: Literal["sequence", "names"] = "sequence"
    frame_step: Annotated[int, Field(ge=1, le=MAX_CLIP_FRAMES), NUMBER] = 1
    id_key: Annotated[str, Field(min_length=1, max_length=MAX_ID_KEY)] | None = None

    @field_validator("frame_range")
    @classmethod
    def _range(cls, value: list[int] | None) -> list[int] | None:
        if value is not None and value[0] > value[1]:
            raise ValueError(f"first frame {value[0]} is after the last {value[1]}")
        return value

    @property
    def numbering(self) -> FrameNumbering:
        """The numbering of the clip's image folder (:class:`~omnibench.clips.sources.FrameNumbering`)."""
        return numbering(self.frame_numbers, self.frame_step)

    @field_validator("id")
    @classmethod
    def _clip_id(cls, value: str) -> str:
        problem = clip_id_problem(value)
        if problem:
            raise ValueError(problem)
        return value


def open_clip(path: str | Path, format: str | None = None, clip_id: str | None = None,
              options: ReadOptions | None = None, allow_outside: bool = False) -> Clip:
    """Open a clip, detecting its format when ``format`` is None.

    Parameters
    ----------
    path : str or Path
        Annotation file, dataset folder, or manifest YAML.
    format : str, optional
        One of :data:`FORMATS` (or ``manifest``).
    clip_id : str, optional
        Clip name (selects the video in a multi-video COCO file).
    options : ReadOptions, optional
        Further facts for foreign formats (``clip_id`` overrides its ``clip_id``); its ``frames`` may lie
        anywhere (the caller named them).
    allow_outside : bool
        Read paths the annotation names outside the dataset folder and the data root too (a manifest: also
        outside its folder), with a warning.

    Raises
    ------
    OmnibenchError
        For a missing path, an undetectable or unknown format, a path outside where it may lie, or any reader
        error.
    """
    path = Path(path)
    if not path.exists():
        raise OmnibenchError(str(path), "clip not found")
    fmt = format or detect_format(path)
    if fmt == "manifest":
        return open_manifest(path, allow_outside=allow_outside)
    if fmt not in FORMATS:
        raise OmnibenchError(str(path), f"unknown format {fmt!r} (choose from {', '.join(FORMATS)})")
    options = options or ReadOptions()
    if clip_id is not None:
        options = replace(options, clip_id=clip_id)
    named = (path if path.is_dir() else path.parent, *([options.frames] if options.frames is not None else []))
    rule = replace(options.paths, folders=(*options.paths.folders, *named),
                   allow_outside=allow_outside or options.paths.allow_outside, outside=[])
    return _noted(_read(fmt, path, replace(options, paths=rule)), rule)


def detect_format(path: Path) -> str:
    """The format of ``path`` (see the module docstring), or an error saying what was looked for."""
    name = path.name.lower()
    if path.is_dir():
        if (path / "clip.omnibench.json").is_file():
            return "native"
        from omnibench.clips.formats.cdnet import is_cdnet_folder
        from omnibench.clips.formats.voc import is_voc_folder
        from omnibench.clips.formats.yolo import is_yolo_folder

        if is_cdnet_folder(path):
            return "cdnet"
        if (path / "gt" / "gt.txt").is_file() or (path / "seqinfo.ini").is_file():
            return "mot"
        if is_yolo_folder(path):
            return "yolo"
        if is_voc_folder(path):
            return "voc"
        raise OmnibenchError(str(path), "cannot tell the format of this folder (no clip.omnibench.json, "
                             "input/ + groundtruth/, gt/gt.txt, labels/ or Annotations/); give --format")
    if name.endswith(NATIVE_SUFFIX):
        return "native"
    if name.endswith((".yaml", ".yml")):
        return "manifest"
    if name.endswith(".txt"):
        return "mot"
    if name.endswith(".xml"):
        from omnibench.clips.formats.detrac import is_detrac_xml

        return "detrac" if is_detrac_xml(path) else "cvat"
    if name.endswith(".json"):
        with path.open("rb") as fh:
            head = fh.read(4096)
        return "native" if b'"omnibench-clip"' in head else "coco"
    raise OmnibenchError(str(path), "cannot tell the format of this file; give --format "
                         f"({', '.join(FORMATS)})")


def load_manifest(path: str | Path) -> tuple[Manifest, Path]:
    """Read and validate a manifest; return it with its data path resolved.

    Raises
    ------
    OmnibenchError
        For a missing file, YAML syntax error (with line), unknown or missing key,
        bad value, unset data root or missing data (saying where the data comes from).
    """
    path = Path(path)
    raw = storage.read_yaml(path, "manifest")
    if not isinstance(raw, dict):
        raise OmnibenchError(str(path), "a manifest must be a mapping (format, path, class_map, ...)")
    try:
        manifest = Manifest.model_validate(raw)
    except pydantic.ValidationError as exc:
        err = exc.errors()[0]
        key = ".".join(str(p) for p in err["loc"])
        msg = unknown_key(err["loc"][-1], model_keys(Manifest, err["loc"])) if err["type"] == "extra_forbidden" else (
            "required key is missing" if err["type"] == "missing" else f"{err['msg']} (got {err.get('input')!r})")
        raise OmnibenchError(f"{path}: {key}", msg) from None
    data = _resolve_data_path(manifest, path)
    return manifest, data


def open_manifest(path: str | Path, allow_outside: bool = False) -> Clip:
    """Open the clip a manifest describes (see :class:`Manifest`).

    ``path``, ``annotation``, ``frames`` and the paths the annotation names must lie under the data root or the
    manifest's folder unless the manifest says ``allow_outside: true`` (or ``allow_outside`` is given).
    """
    path = Path(path)
    manifest, data = load_manifest(path)
    rule = PathRule(folders=(path.parent,), allow_outside=allow_outside or manifest.allow_outside, manifest=path)
    rule.check(data, f"{path}: path")
    target = rule.check(data / manifest.annotation, f"{path}: annotation") if manifest.annotation else data
    frames = rule.check(data / manifest.frames, f"{path}: frames") if manifest.frames else None
    options = ReadOptions(
        clip_id=manifest.id, frames=frames,
        frame_pattern=manifest.frame_pattern, fps=manifest.fps, projection=manifest.projection,
        camera=manifest.camera,
        class_map=ClassMap(manifest.class_map, f"{path}: class_map") if manifest.class_map else None,
        exhaustive=manifest.exhaustive, min_object_area_px=manifest.min_object_area_px,
        unlabelled_empty=manifest.unlabelled_frames == "empty", duplicate_ids=manifest.duplicate_ids, paths=rule,
        frame_range=(manifest.frame_range[0] - 1, manifest.frame_range[1]) if manifest.frame_range else None,
        numbering=manifest.numbering, id_key=manifest.id_key,
    )
    clip = _noted(_read(manifest.format, target, options), rule)
    if manifest.frame_size and tuple(manifest.frame_size) != tuple(clip.info.frame_size):
        raise OmnibenchError(f"{path}: frame_size", f"the manifest says {manifest.frame_size[0]}x"
                             f"{manifest.frame_size[1]}, the frames are {clip.info.frame_size[0]}x{clip.info.frame_size[1]}")
    return replace(clip, inputs=(ClipInput("manifest", path), *clip.inputs))


def _noted(clip: Clip, rule: PathRule) -> Clip:
    """``clip`` with the warning of the paths outside its rule allowed, if any."""
    note = rule.note()
    return clip if note is None else replace(clip, warnings=(*clip.warnings, note))


def numbering(frame_numbers: str, frame_step: int) -> FrameNumbering:
    """The numbering ``frame_numbers`` (``sequence`` or ``names``) and ``frame_step`` name: a step past 1 takes
    the numbers from the names and checks their spacing; ``names`` alone accepts any increasing numbers."""
    if frame_step > 1:
        return FrameNumbering(from_names=True, step=frame_step)
    return FrameNumbering(from_names=True, step=None) if frame_numbers == "names" else FrameNumbering()


def _native(path: Path, options: ReadOptions) -> Clip:
    from omnibench.clips.formats.native import read_native

    return read_native(path / "clip.omnibench.json" if path.is_dir() else path, options)


def _reader(module: str, name: str) -> Callable[[Path, ReadOptions], Clip]:
    """The reader ``name`` of ``omnibench.clips.formats.<module>``, imported when it first reads (a MOTChallenge
    sequence loads no XML, image-folder or Parquet reader)."""
    def read(path: Path, options: ReadOptions) -> Clip:
        reader: Callable[[Path, ReadOptions], Clip] = getattr(
            importlib.import_module(f"omnibench.clips.formats.{module}"), name)
        return reader(path, options)

    read.__name__ = read.__qualname__ = name
    return read


#: The reader of each format, by its name (:data:`omnibench.clips.choices.FORMAT_NAMES` lists the same names, for
#: the command line's help texts; ``tests/clips/test_format_lists.py`` keeps them equal).
READERS: dict[str, Callable[[Path, ReadOptions], Clip]] = {
    "native": _native, "mot": _reader("mot", "read_mot"), "cdnet": _reader("cdnet", "read_cdnet"),
    "coco": _reader("coco", "read_coco"), "cvat": _reader("cvat", "read_cvat"),
    "detrac": _reader("detrac", "read_detrac"), "yolo": _reader("yolo", "read_yolo"),
    "voc": _reader("voc", "read_voc")}


def _read(fmt: str, path: Path, options: ReadOptions) -> Clip:
    clip = READERS[fmt](path, options)
    if options.frame_range is None:
        return clip
    info = clip.info
    evaluated = scored_range(info.evaluated_frames, options.frame_range, info.num_frames, f"{path}: frame range")
    return replace(clip, info=replace(info, evaluated_frames=evaluated))


def _resolve_data_path(manifest: Manifest, manifest_path: Path) -> Path:
    names = references(manifest.path)

    def missing(name: str) -> str:
        raise OmnibenchError(f"{manifest_path}: path", f"the data root {name} is not set; this clip is "
                             f"{manifest.data_source}; set {name} to the folder that holds it ({manifest.path})")

    resolved = Path(expand(manifest.path, missing, empty_is_unset=True)).expanduser()
    if not resolved.is_absolute():
        resolved = manifest_path.parent / resolved
    if not resolved.exists():
        via = f" (from {', '.join(sorted(set(names)))})" if names else ""
        raise OmnibenchError(f"{manifest_path}: path", f"data not found at {resolved}{via}; this clip is "
                             f"{manifest.data_source}")
    return resolved


def manifest_id(path: str | Path) -> str | None:
    """The ``id`` a manifest gives its clip (what ``clips add --id`` wrote), read without opening the clip: the clip
    id of ``run`` as of ``evaluate`` and ``clips inspect``. None when the file holds no valid id (opening the clip
    then says what is wrong)."""
    raw = storage.read_yaml(Path(path), "manifest")
    value = raw.get("id") if isinstance(raw, dict) else None
    return value if isinstance(value, str) and clip_id_problem(value) is None else None


def open_source(kind: str, path: str | Path, format: str | None, clip_id: str) -> Clip:
    """Open a clip as a run refers to it: a ``manifest`` YAML or a ``path`` (native, real formats), under ``clip_id``."""
    clip = open_manifest(path) if kind == "manifest" else open_clip(path, format=format)
    if clip.info.clip_id == clip_id:
        return clip
    return replace(clip, info=replace(clip.info, clip_id=clip_id))


def open_source_frames(kind: str, path: str | Path, format: str | None, clip_id: str) -> Clip:
    """:func:`open_source` without the annotation where the format allows it: the clip's info and frames.

    A native clip reads the head of its annotation file alone
    (:func:`omnibench.clips.formats.native.read_native_frames`: no ground truth, label images or ROI; the same
    info and frames); any other clip is opened in full.
    """
    p = Path(path)
    if kind == "manifest" or not p.exists() or (format or detect_format(p)) != "native":
        return open_source(kind, path, format, clip_id)
    from omnibench.clips.formats.native import read_native_frames

    paths = ReadOptions().paths
    rule = replace(paths, folders=(*paths.folders, p if p.is_dir() else p.parent), outside=[])
    clip = read_native_frames(p / "clip.omnibench.json" if p.is_dir() else p, ReadOptions(paths=rule))
    return clip if clip.info.clip_id == clip_id else replace(clip, info=replace(clip.info, clip_id=clip_id))
