"""Register a foreign annotated clip: write the manifest that ``run`` and ``evaluate`` open (``omnibench clips add``).

The annotation is read with the given frames exactly as the manifest will read it (format
detected, frame count and size checked against the annotation), so a manifest is only written
for a clip that opens. Paths in the manifest are relative to the manifest's folder, or under
``${OMNIBENCH_DATA}`` when the annotation lies below that data root. When the annotation or the frames lie
outside both, the files were named on the command line: the manifest says ``allow_outside: true``
(:mod:`omnibench.clips.formats.paths`) and the clip carries a warning saying so.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import yaml

from omnibench import storage
from omnibench.clips.classes import ClassMap
from omnibench.clips.formats.options import ReadOptions, relative_path
from omnibench.clips.formats.paths import DATA_ROOT, data_root
from omnibench.clips.groundtruth import DuplicateIds
from omnibench.clips.loader import FORMATS, detect_format, open_clip
from omnibench.clips.model import Clip, Projection
from omnibench.containment import escapes
from omnibench.errors import OmnibenchError

__all__ = ["DATA_ROOT", "add_clip", "parse_class_map"]


def parse_class_map(pairs: list[str]) -> dict[str, str | None]:
    """``LABEL=CLASS`` items (``CLASS`` ``null`` or empty = not an object) as a class map.

    Raises
    ------
    OmnibenchError
        ``--class-map`` for an item without ``=`` or with a class that is not canonical.
    """
    mapping: dict[str, str | None] = {}
    for item in pairs:
        label, sep, cls = item.partition("=")
        if not sep or not label.strip():
            raise OmnibenchError("--class-map", f"expected LABEL=CLASS, got {item!r}")
        mapping[label.strip()] = None if cls.strip() in ("", "null", "~") else cls.strip()
    ClassMap(mapping, "--class-map")
    return mapping


def add_clip(annotation: str | Path, frames: str | Path, out: str | Path, *, fps: float | None = None,
             format: str | None = None, class_map: dict[str, str | None] | None = None,
             projection: Projection = "perspective", clip_id: str | None = None,
             exhaustive: bool | None = None, duplicate_ids: DuplicateIds = "error") -> tuple[Path, Clip]:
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

    Returns
    -------
    (Path, Clip)
        The manifest written and the clip it opens.

    Raises
    ------
    OmnibenchError
        For a missing annotation or frames, a native clip (it needs no manifest), an unknown
        format, or anything the reader refuses (frame count or size differing from the annotation).
    """
    annotation, frames, out = Path(annotation), Path(frames), Path(out)
    for path, what in ((annotation, "annotation"), (frames, "frames")):
        if not path.exists():
            raise OmnibenchError(str(path), f"{what} not found")
    fmt = format or detect_format(annotation)
    if fmt == "native" or fmt not in FORMATS:
        raise OmnibenchError(str(annotation), "a native clip needs no manifest (give its path in a config)"
                             if fmt == "native" else f"unknown format {fmt!r} (choose from "
                             f"{', '.join(f for f in FORMATS if f != 'native')})")
    options = ReadOptions(clip_id=clip_id, frames=frames, fps=fps, projection=projection,
                          class_map=ClassMap(class_map, "--class-map") if class_map else None, exhaustive=exhaustive,
                          duplicate_ids=duplicate_ids)
    clip = open_clip(annotation, format=fmt, options=options)
    info = clip.info
    base = annotation.parent.resolve()
    manifest: dict[str, Any] = {
        "manifest_version": 1, "id": info.clip_id,
        "description": f"{fmt} annotation {annotation.name}: {info.num_frames} frames {info.frame_size[0]}x"
                       f"{info.frame_size[1]} at {info.fps:g} fps",
        "data_source": f"{annotation.resolve()} with frames {frames.resolve()} (registered by omnibench clips add)",
        "format": fmt, "path": _location(base, out.parent.resolve()), "annotation": annotation.name,
        "frames": relative_path(frames.resolve(), base), "projection": info.projection,
        "frame_size": list(info.frame_size), "fps": fps, "camera": {}, "class_map": class_map or {},
        "exhaustive": info.exhaustive, "duplicate_ids": duplicate_ids,
    }
    root = data_root()
    roots = [out.parent.resolve(), *([root.resolve()] if root is not None else [])]
    outside = [str(p) for p in (base, frames.resolve()) if escapes(p, roots)]
    if outside:
        manifest["allow_outside"] = True
        clip = replace(clip, warnings=(*clip.warnings, f"{', '.join(outside)} lie outside the manifest's folder and "
                                       "the data root; the manifest allows it (allow_outside: true)"))
    text = yaml.safe_dump(manifest, sort_keys=False, allow_unicode=True)
    return storage.write_text(out, text), clip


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
