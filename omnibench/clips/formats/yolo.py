"""YOLO detection labels (one ``.txt`` per image), read and write (``docs/formats.md``).

Layout (Ultralytics / Darknet)::

    folder/
      images/000000.jpg ...       # the frames, numbered (or data.yaml ``train``, or options.frames)
      labels/000000.txt ...       # one file per image, same stem: "class cx cy w h" per line
      classes.txt | data.yaml     # class names: one per line, or ``names:`` (list or {index: name})

Coordinates are normalised by the image width and height (``cx``, ``cy`` the box centre);
the frames of a clip share one size (the frame source checks every frame against the first),
so they are converted with that size. An empty label file is a frame without objects; a
missing one is an error unless ``options.unlabelled_empty`` (manifest ``unlabelled_frames:
empty``) says unlabelled frames are empty. Class indices become names through the names
file, then go through the class map (default: common names); without a names file the
index itself is the label (map it in the manifest's ``class_map``). YOLO carries no track
ids, ignore flags or frame rate: clips read from it have frame-level statistics only
(``has_track_ids`` False) and fps 30 unless the manifest or ``data.yaml``'s ``fps`` says
otherwise. The writer stores ``labels/``, a ``data.yaml`` with the canonical class names,
the frame rate and the image folder (``train``, relative to the file), and no images.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import yaml

from omnibench import storage
from omnibench.camera.seam import Box
from omnibench.clips.classes import COMMON_LABELS, ClassMap
from omnibench.clips.formats.options import ReadOptions, assemble_clip, frameless_size, relative_path
from omnibench.clips.groundtruth import GroundTruthBuilder
from omnibench.clips.model import CANONICAL_CLASSES, Clip, ClipInfo, ClipInput, GroundTruthObject
from omnibench.clips.sources import AnnotationOnlySource, ImageFolderSource, ImageListSource, annotation_order
from omnibench.errors import OmnibenchError


def is_yolo_folder(path: Path) -> bool:
    """True for a folder with ``labels/`` and ``images/``, ``classes.txt`` or ``data.yaml``."""
    return (path / "labels").is_dir() and any(
        (path / name).exists() for name in ("images", "classes.txt", "data.yaml"))


def read_yolo(path: str | Path, options: ReadOptions | None = None) -> Clip:
    """Read a YOLO folder (module docstring) as one clip, frame ``i`` = the ``i``-th numbered image.

    Raises
    ------
    OmnibenchError
        ``<label file>:LINE`` for a line that is not ``class cx cy w h`` numbers, a
        negative size, an unknown class index or label, a box entirely outside the image;
        ``<label file>`` for a missing label file (unless unlabelled frames are empty) or a
        label file of no image; the names file for bad names.
    """
    options = options or ReadOptions()
    folder = Path(path)
    if not (folder / "labels").is_dir():
        raise OmnibenchError(str(folder), "not a YOLO folder: no labels/ subfolder")
    config = _data_yaml(folder)
    names = _names(folder, config)
    source = _frames(folder, config, options)
    width, height = source.size
    projection = options.projection or "perspective"
    class_map = options.class_map or ClassMap(COMMON_LABELS, "YOLO class map")
    builder = GroundTruthBuilder(len(source), float(width) if projection in ("dual_fisheye", "equirect") else None,
                                 (width, height))
    stems = {f.stem: i for i, f in enumerate(source.files)}
    inputs = [ClipInput("annotation", folder / name) for name in ("data.yaml", "classes.txt")
              if (folder / name).is_file()]
    for label_file in sorted((folder / "labels").glob("*.txt")):
        if label_file.stem not in stems:
            raise OmnibenchError(str(label_file), f"label file of no frame image (no {label_file.stem}.* in "
                                 f"{source.path})")
    for i, image in enumerate(source.files):
        label_file = folder / "labels" / f"{image.stem}.txt"
        if not label_file.is_file():
            if options.unlabelled_empty:
                continue
            raise OmnibenchError(str(label_file), f"label file missing for frame {i + 1} ({image.name}); set "
                                 "unlabelled_frames: empty in the manifest if unlabelled frames have no objects")
        inputs.append(ClipInput("annotation", label_file))
        for line_no, line in enumerate(storage.read_text(label_file, "YOLO label file").splitlines(), start=1):
            if not line.strip():
                continue
            where = f"{label_file}:{line_no}"
            obj = _object(line, names, class_map, (width, height), where)
            if obj is not None:
                builder.add(i, obj, where)
    info = ClipInfo(
        clip_id=options.clip_id or folder.resolve().name, fps=options.frame_rate(_fps(config, folder), str(source.path)),
        frame_size=(width, height), num_frames=len(source), projection=projection, camera=dict(options.camera),
        exhaustive=True if options.exhaustive is None else options.exhaustive, has_track_ids=False,
        source=str(folder),
    )
    return assemble_clip(info, source, folder / "labels", builder.build(), inputs=inputs)


def write_yolo(folder: str | Path, info: ClipInfo, ground_truth: Mapping[int, Iterable[GroundTruthObject]], *,
               image_files: Sequence[Path]) -> Path:
    """Write ``labels/<image stem>.txt`` for every frame and ``data.yaml`` (module docstring).

    Parameters
    ----------
    folder : str or Path
        The YOLO folder.
    info : ClipInfo
        The clip (its reference size normalises the boxes).
    ground_truth : mapping
        Objects per 0-based frame.
    image_files : sequence of Path
        The frame images, in frame order, all in one folder.

    Returns
    -------
    Path
        The ``data.yaml`` written.
    """
    folder = Path(folder)
    files = [Path(f) for f in image_files]
    if len(files) != info.num_frames:
        raise OmnibenchError(str(folder), f"{len(files)} images for {info.num_frames} frames")
    image_dirs = {f.parent.resolve() for f in files}
    if len(image_dirs) != 1:
        raise OmnibenchError(str(folder), "YOLO needs the frame images in one folder")
    width, height = info.ref_size
    index = {cls: k for k, cls in enumerate(CANONICAL_CLASSES)}
    for i, image in enumerate(files):
        lines = []
        for o in ground_truth.get(i, ()):
            b = o.box
            lines.append(f"{index[o.cls]} {(b.x + b.w / 2) / width:.8f} {(b.y + b.h / 2) / height:.8f} "
                         f"{b.w / width:.8f} {b.h / height:.8f}\n")
        storage.write_text(folder / "labels" / f"{image.stem}.txt", "".join(lines))
    doc = {"path": ".", "train": relative_path(image_dirs.pop(), folder.resolve()),
           "names": dict(enumerate(CANONICAL_CLASSES)), "fps": info.fps}
    return storage.write_text(folder / "data.yaml", yaml.safe_dump(doc, sort_keys=False))


def _data_yaml(folder: Path) -> dict:
    path = folder / "data.yaml"
    if not path.is_file():
        return {}
    doc = storage.read_yaml(path, "YOLO data.yaml")
    if not isinstance(doc, dict):
        raise OmnibenchError(str(path), "data.yaml must be a mapping (names, train, ...)")
    return doc


def _names(folder: Path, config: dict) -> list[str] | None:
    """Class names by index, from ``data.yaml`` ``names`` or ``classes.txt``; None when neither exists."""
    if "names" in config:
        names = config["names"]
        where = f"{folder / 'data.yaml'}: names"
        if isinstance(names, dict):
            if sorted(names) != list(range(len(names))):
                raise OmnibenchError(where, "indices must be 0, 1, ..., n-1")
            return [str(names[k]) for k in range(len(names))]
        if isinstance(names, list):
            return [str(n) for n in names]
        raise OmnibenchError(where, "must be a list of names or a mapping index -> name")
    classes = folder / "classes.txt"
    if classes.is_file():
        return [line.strip() for line in storage.read_text(classes, "YOLO classes.txt").splitlines() if line.strip()]
    return None


def _frames(folder: Path, config: dict, options: ReadOptions) -> ImageListSource:
    if options.without_frames is not None:
        return AnnotationOnlySource(annotation_order(sorted((folder / "labels").glob("*.txt"))),
                                    frameless_size(options, None, str(folder)), options.fps, str(folder / "labels"))
    if options.frames is not None:
        return ImageFolderSource(options.frames, options.frame_pattern, numbering=options.numbering)
    train = config.get("train")
    if isinstance(train, str):
        base = folder / str(config.get("path", "."))
        images = options.paths.check(base / train, f"{folder / 'data.yaml'}: path and train", base=folder)
        return ImageFolderSource(images, options.frame_pattern, numbering=options.numbering)
    if (folder / "images").is_dir():
        return ImageFolderSource(folder / "images", options.frame_pattern, numbering=options.numbering)
    raise OmnibenchError(str(folder), "no frame images: expected images/, data.yaml 'train', or frames in a manifest")


def _fps(config: dict, folder: Path) -> float | None:
    fps = config.get("fps")
    if fps is None:
        return None
    if isinstance(fps, bool) or not isinstance(fps, int | float) or not (math.isfinite(fps) and fps > 0):
        raise OmnibenchError(f"{folder / 'data.yaml'}: fps", f"must be a positive number, got {fps!r}")
    return float(fps)


def _object(line: str, names: list[str] | None, class_map: ClassMap, size: tuple[int, int],
            where: str) -> GroundTruthObject | None:
    fields = line.split()
    if len(fields) != 5:
        raise OmnibenchError(where, f"expected 'class cx cy w h' (5 fields), got {len(fields)}")
    try:
        index = int(fields[0])
        cx, cy, w, h = (float(v) for v in fields[1:])
    except ValueError:
        raise OmnibenchError(where, f"class must be an integer and cx cy w h numbers, got {line.strip()!r}") from None
    if not all(math.isfinite(v) for v in (cx, cy, w, h)):
        raise OmnibenchError(where, "coordinates must be finite")
    if w < 0 or h < 0:
        raise OmnibenchError(where, f"negative width or height ({w}, {h})")
    if names is None:
        label = str(index)
    elif 0 <= index < len(names):
        label = names[index]
    else:
        raise OmnibenchError(where, f"class index {index} is not in the {len(names)} class names")
    cls = class_map.canonical(label, where)
    if cls is None:
        return None
    width, height = size
    return GroundTruthObject(None, cls, Box((cx - w / 2) * width, (cy - h / 2) * height, w * width, h * height))
