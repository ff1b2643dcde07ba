"""COCO detection JSON for image sequences, read and write.

A COCO file lists ``images`` (``id``, ``file_name``, ``width``, ``height``), ``categories``
(``id``, ``name``) and ``annotations`` (``image_id``, ``category_id``, ``bbox = [x, y, w, h]``, or the
rotated ``[cx, cy, w, h, angle]`` of the fisheye people sets CEPDOF, HABBOF and WEPDTOF: centre, size and
degrees clockwise, kept as ``GroundTruthObject.angle_deg``; the writer writes rotated boxes so).
For video (``docs/formats.md``): the frame order comes from ``frame_id`` (and ``video_id``,
COCO-VID style, with a ``videos`` list) when present, else from the number in the file
name; track ids come from ``track_id`` or ``instance_id`` when present, or from the key
``ReadOptions.id_key`` names (``--id-key person_id``); an id-like key that is not read gives one warning. ``iscrowd`` or
``ignore`` marks do-not-care objects. Optional per-annotation keys the writer adds and the
reader understands: ``visibility``, ``distance_m``, ``group_id``, ``subclass``.
The writer also records ``info.fps`` and ``info.evaluated_frames`` (0-based half-open), which
the reader uses when present. Category names go through the class map (default: common names such as ``car``, ``person``).
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from omnibench import storage
from omnibench.camera.seam import Box
from omnibench.clips.classes import COMMON_LABELS, ClassMap
from omnibench.clips.formats.options import ReadOptions, assemble_clip, frameless_size
from omnibench.clips.groundtruth import GroundTruthBuilder
from omnibench.clips.limits import MAX_CLIP_FPS, fps_problem
from omnibench.clips.model import CANONICAL_CLASSES, Clip, ClipInfo, GroundTruthObject
from omnibench.clips.sources import AnnotationOnlySource, FrameNumbering, ImageListSource
from omnibench.errors import OmnibenchError

_NUMBER = re.compile(r"(\d+)")


def read_coco(path: str | Path, options: ReadOptions | None = None) -> Clip:
    """Read a COCO detection file describing one image sequence.

    Parameters
    ----------
    path : str or Path
        The JSON file. Image ``file_name`` values are relative to ``options.frames``
        when given, else to the JSON file's folder (or its ``images/`` subfolder); each must lie where
        ``options.paths`` lets it (:mod:`omnibench.clips.formats.paths`).
    options : ReadOptions, optional
        ``clip_id`` selects the video (by name or id) of a multi-video file; ``fps``
        (default 30, COCO has none), ``projection``, ``camera``, ``class_map``, ``exhaustive``.

    Raises
    ------
    OmnibenchError
        For malformed JSON (with line), missing keys, duplicate or missing frame
        numbers, an annotation naming an unknown image or category, a bad ``bbox``, an
        unknown class, a duplicate track id in one frame, missing image files, or an image outside where it
        may lie.
    """
    options = options or ReadOptions()
    path = Path(path)
    doc = _load(path)
    images = _list(doc, "images", path)
    annotations = _list(doc, "annotations", path)
    categories = {c.get("id"): str(c.get("name")) for c in doc.get("categories") or [] if isinstance(c, dict)}
    all_image_ids = {img.get("id") for img in images if isinstance(img, dict)}
    images, video_name = _select_video(images, doc.get("videos") or [], options.clip_id, path)
    ordered = _frame_order(images, path, options.numbering)
    frame_of = {img["id"]: i for i, img in enumerate(ordered)}
    try:
        sizes = {(_integer(img.get("width", 0), "width"), _integer(img.get("height", 0), "height")) for img in ordered}
    except (TypeError, ValueError):
        raise OmnibenchError(f"{path}: images", "image width and height must be integers") from None
    if len(sizes) != 1 or min(next(iter(sizes))) <= 0:
        raise OmnibenchError(f"{path}: images", f"images need one common positive width and height (got {sorted(sizes)})")
    size = next(iter(sizes))
    class_map = options.class_map or ClassMap(COMMON_LABELS, "COCO class map")
    projection = options.projection or "perspective"
    builder = GroundTruthBuilder(len(ordered), size[0] if projection in ("dual_fisheye", "equirect") else None, size,
                                 duplicate_ids=options.duplicate_ids)
    any_id = False
    for k, ann in enumerate(annotations):
        if not isinstance(ann, dict):
            raise OmnibenchError(f"{path}: annotations[{k}]", "an annotation must be an object")
        if ann.get("image_id") not in frame_of:
            if ann.get("image_id") in all_image_ids:
                continue  # an image of another video in the file
            raise OmnibenchError(f"{path}: annotations[{k}]", f"image_id {ann.get('image_id')!r} is not in images")
        frame = frame_of[ann["image_id"]]
        where = f"{path}: annotations[{k}] (frame {frame + 1})"
        obj = _object(ann, categories, class_map, where, options.id_key)
        if obj is None:
            continue
        any_id = any_id or obj.track_id is not None
        builder.add(frame, obj, where)
    if options.id_key is not None and not any(isinstance(a, dict) and options.id_key in a for a in annotations):
        raise OmnibenchError(f"{path}: annotations", f"no annotation has the id key {options.id_key!r} "
                             f"(--id-key, manifest id_key){_keys_hint(annotations)}")
    ground_truth = builder.build()
    if any_id and any(o.track_id is None and not o.ignore for objs in ground_truth.values() for o in objs):
        raise OmnibenchError(str(path), "some annotations have a track_id and others none: use one or the other "
                             "(ignored ones, iscrowd or ignore, may have none)")
    meta = doc.get("info") if isinstance(doc.get("info"), dict) else {}
    if options.without_frames is not None:
        source: ImageListSource = AnnotationOnlySource(
            [Path(str(img["file_name"])) for img in ordered], frameless_size(options, size, f"{path}: images"),
            options.fps or _fps(meta, path), str(path))
    else:
        base = _image_base(path, ordered[0]["file_name"], options)
        files = [options.paths.check(base / img["file_name"], f"{path}: image {img['id']!r} file_name",
                                     base=path.parent) for img in ordered]
        source = ImageListSource(files, options.frame_rate(_fps(meta, path), str(base)), str(base))
    info = ClipInfo(
        clip_id=options.clip_id or video_name or path.stem, fps=source.fps, frame_size=size,
        num_frames=len(ordered), projection=projection, camera=dict(options.camera),
        evaluated_frames=_evaluated(meta, len(ordered), path),
        exhaustive=True if options.exhaustive is None else options.exhaustive,
        has_track_ids=any_id or not ground_truth, source=str(path),
    )
    hint = () if any_id or options.id_key is not None else _id_hint(annotations, path)
    return assemble_clip(info, source, path, ground_truth, warnings=(*builder.warnings(str(path)), *hint))


def write_coco(path: str | Path, info: ClipInfo, ground_truth: Mapping[int, Iterable[GroundTruthObject]], *,
               image_files: Sequence[str] | None = None) -> Path:
    """Write a COCO detection file (one video) for a clip's ground truth.

    Parameters
    ----------
    path : str or Path
        The JSON file.
    info : ClipInfo
        The clip.
    ground_truth : mapping
        Objects per 0-based frame.
    image_files : sequence of str, optional
        ``file_name`` of each frame, relative to the JSON file (default ``%06d.jpg``).

    Returns
    -------
    Path
        ``path``.
    """
    if image_files is not None and len(image_files) != info.num_frames:
        raise OmnibenchError(str(path), f"{len(image_files)} image names for {info.num_frames} frames")
    width, height = info.ref_size
    names = list(image_files) if image_files is not None else [f"{i:06d}.jpg" for i in range(info.num_frames)]
    images = [{"id": i + 1, "file_name": names[i], "width": width, "height": height, "frame_id": i, "video_id": 1}
              for i in range(info.num_frames)]
    category = {cls: i + 1 for i, cls in enumerate(CANONICAL_CLASSES)}
    annotations = []
    for frame in sorted(ground_truth):
        for o in ground_truth[frame]:
            b = o.box
            bbox = [round(b.x, 3), round(b.y, 3), round(b.w, 3), round(b.h, 3)] if o.angle_deg == 0 else \
                [round(b.x + b.w / 2, 3), round(b.y + b.h / 2, 3), round(b.w, 3), round(b.h, 3), round(o.angle_deg, 3)]
            ann: dict[str, Any] = {
                "id": len(annotations) + 1, "image_id": frame + 1, "category_id": category[o.cls],
                "bbox": bbox, "area": round(b.area, 3), "iscrowd": 0,
            }
            if o.track_id is not None:
                ann["track_id"] = o.track_id
            if o.ignore:
                ann["ignore"] = 1
            if o.visibility != 1.0:
                ann["visibility"] = o.visibility
            if o.distance_m is not None:
                ann["distance_m"] = o.distance_m
            if o.group_id is not None:
                ann["group_id"] = o.group_id
            if o.subclass is not None:
                ann["subclass"] = o.subclass
            annotations.append(ann)
    doc = {
        "info": {"description": f"omnibench clip {info.clip_id}", "fps": info.fps,
                 "evaluated_frames": list(info.evaluated_frames) if info.evaluated_frames else None},
        "videos": [{"id": 1, "name": info.clip_id}],
        "images": images,
        "annotations": annotations,
        "categories": [{"id": i, "name": cls} for cls, i in category.items()],
    }
    return storage.write_text(path, json.dumps(doc, separators=(",", ":")) + "\n")


def _load(path: Path) -> dict:
    doc = storage.read_json(path, "COCO file")
    if not isinstance(doc, dict):
        raise OmnibenchError(str(path), "a COCO file must be a JSON object with images and annotations")
    return doc


def _list(doc: dict, key: str, path: Path) -> list:
    v = doc.get(key)
    if not isinstance(v, list):
        raise OmnibenchError(f"{path}: {key}", "required list is missing")
    return v


def _select_video(images: list, videos: list, clip_id: str | None, path: Path) -> tuple[list, str | None]:
    """The images of one video (all images when the file has at most one video)."""
    video_ids = sorted({img.get("video_id") for img in images if isinstance(img, dict)} - {None}, key=str)
    if len(video_ids) <= 1:
        name = next((str(v.get("name")) for v in videos if isinstance(v, dict) and v.get("id") in video_ids), None)
        return images, name
    names = {v.get("id"): str(v.get("name")) for v in videos if isinstance(v, dict)}
    if clip_id is None:
        listed = ", ".join(names.get(v, str(v)) for v in video_ids)
        raise OmnibenchError(str(path), f"the file holds {len(video_ids)} videos ({listed}): choose one by clip id")
    chosen = [v for v in video_ids if names.get(v) == clip_id or str(v) == clip_id]
    if not chosen:
        raise OmnibenchError(str(path), f"no video named {clip_id!r} (videos: "
                             f"{', '.join(names.get(v, str(v)) for v in video_ids)})")
    return [img for img in images if img.get("video_id") == chosen[0]], names.get(chosen[0], str(chosen[0]))


def _frame_order(images: list, path: Path, numbering: FrameNumbering) -> list[dict]:
    """Images sorted by ``frame_id`` (or the number in ``file_name``), checked for duplicates and for gaps (a
    sampled set: steps of ``numbering.step``, any step when it is None)."""
    for k, img in enumerate(images):
        if not isinstance(img, dict) or "id" not in img or not isinstance(img.get("file_name"), str):
            raise OmnibenchError(f"{path}: images[{k}]", "an image needs an id and a file_name")
    if not images:
        raise OmnibenchError(f"{path}: images", "no images")
    if all("frame_id" in img for img in images):
        keyed = [(img["frame_id"], img) for img in images]
        what = "frame_id"
    else:
        keyed = []
        for k, img in enumerate(images):
            digits = _NUMBER.findall(Path(img["file_name"]).stem)
            if not digits:
                raise OmnibenchError(f"{path}: images[{k}]", f"no frame_id and no number in file_name {img['file_name']!r}")
            keyed.append((int(digits[-1]), img))
        what = "file name number"
    keyed.sort(key=lambda kv: kv[0])
    for (a, _), (b, img) in zip(keyed, keyed[1:], strict=False):
        if b == a:
            raise OmnibenchError(f"{path}: image {img['file_name']}", f"{what} {b} appears twice")
        if numbering.step is not None and b != a + numbering.step:
            hint = "" if numbering.sampled else f"; for a sampled set give --frame-step {b - a} or --frame-numbers names"
            raise OmnibenchError(f"{path}: image {img['file_name']}", f"missing frames: {what} jumps from {a} to {b}"
                                 + (f", not by the frame step {numbering.step}" if numbering.sampled else hint))
    return [img for _, img in keyed]


#: Annotation keys that are not track ids although they end in ``id``.
_NOT_TRACK_IDS = frozenset({"id", "image_id", "category_id", "video_id", "group_id", "track_id", "instance_id"})


def _id_like_keys(annotations: list) -> list[str]:
    """Keys of the annotations that look like identities (``person_id``, ``obj_id``; integer values) in first-seen
    order, other than those COCO or omnibench give another meaning."""
    keys: dict[str, None] = {}
    for ann in annotations:
        if isinstance(ann, dict):
            for key, value in ann.items():
                if (key.lower().endswith("id") and key not in _NOT_TRACK_IDS and isinstance(value, int)
                        and not isinstance(value, bool)):
                    keys.setdefault(key)
    return list(keys)


def _id_hint(annotations: list, path: Path) -> tuple[str, ...]:
    """One warning when the annotations carry an id-like key that is not read as the track id."""
    keys = _id_like_keys(annotations)
    if not keys:
        return ()
    return (f"{path}: the annotations carry {', '.join(keys)}, not read as track ids (the clip has none); to read "
            f"tracks from it give --id-key {keys[0]} (manifest id_key: {keys[0]})",)


def _keys_hint(annotations: list) -> str:
    keys = _id_like_keys(annotations)
    return f"; id-like keys present: {', '.join(keys)}" if keys else ""


def _object(ann: dict, categories: dict, class_map: ClassMap, where: str,
            id_key: str | None = None) -> GroundTruthObject | None:
    bbox = ann.get("bbox")
    if not isinstance(bbox, list) or len(bbox) not in (4, 5) or not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in bbox):
        raise OmnibenchError(where, f"bbox must be [x, y, w, h] or rotated [cx, cy, w, h, angle] numbers, got {bbox!r}")
    box, angle = (Box(*(float(v) for v in bbox)), 0.0) if len(bbox) == 4 else (
        Box(float(bbox[0]) - bbox[2] / 2.0, float(bbox[1]) - bbox[3] / 2.0, float(bbox[2]), float(bbox[3])),
        float(bbox[4]))
    cat = ann.get("category_id")
    if cat not in categories:
        raise OmnibenchError(where, f"category_id {cat!r} is not in categories")
    cls = class_map.canonical(categories[cat], where)
    if cls is None:
        return None
    key = id_key or ("track_id" if "track_id" in ann else "instance_id")
    track = ann.get(key)
    distance = ann.get("distance_m")
    try:
        return GroundTruthObject(
            track_id=None if track is None else _integer(track, key), cls=cls, box=box, angle_deg=angle,
            distance_m=None if distance is None else _number(distance, "distance_m"),
            visibility=_number(ann.get("visibility", 1.0), "visibility"),
            group_id=None if ann.get("group_id") is None else _integer(ann["group_id"], "group_id"),
            ignore=_flag(ann, "iscrowd") or _flag(ann, "ignore"),
            subclass=None if ann.get("subclass") is None else str(ann["subclass"]),
        )
    except (TypeError, ValueError) as exc:
        raise OmnibenchError(where, f"bad value: {exc}") from None


def _flag(ann: dict, key: str) -> bool:
    """A 0/1 flag (``iscrowd``, ``ignore``): the integers 0 and 1 or a JSON boolean; absent or null is 0."""
    value = ann.get(key)
    if value is None:
        return False
    if isinstance(value, bool) or (isinstance(value, int) and value in (0, 1)):
        return bool(value)
    raise ValueError(f"{key} must be 0 or 1 (or true or false), got {value!r}")


def _integer(value: Any, key: str) -> int:
    """A JSON integer (an integral float such as ``3.0`` too, below ``2**53`` where floats are exact)."""
    if isinstance(value, int) and not isinstance(value, bool):
        return value
    if isinstance(value, float) and value.is_integer() and abs(value) < 2**53:
        return int(value)
    raise ValueError(f"{key} must be an integer, got {value!r}")


def _number(value: Any, key: str) -> float:
    """A JSON number (not a boolean or a string)."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    raise ValueError(f"{key} must be a number, got {value!r}")


def _fps(meta: dict, path: Path) -> float | None:
    """``info.fps`` written by :func:`write_coco`, else None (COCO has no frame rate)."""
    fps = meta.get("fps")
    if fps is None:
        return None
    if not isinstance(fps, int | float) or isinstance(fps, bool) or fps_problem(float(fps)):
        raise OmnibenchError(f"{path}: info.fps", f"must be a positive number, at most {MAX_CLIP_FPS:g}, got {fps!r}")
    return float(fps)


def _evaluated(meta: dict, num_frames: int, path: Path) -> tuple[int, int] | None:
    """``info.evaluated_frames`` written by :func:`write_coco` (0-based half-open), if any."""
    v = meta.get("evaluated_frames")
    if v is None:
        return None
    if not (isinstance(v, list) and len(v) == 2 and all(isinstance(x, int) for x in v) and 0 <= v[0] < v[1] <= num_frames):
        raise OmnibenchError(f"{path}: info.evaluated_frames", f"expected [start, stop) inside [0, {num_frames}], got {v!r}")
    return v[0], v[1]


def _image_base(path: Path, first_name: str, options: ReadOptions) -> Path:
    if options.frames is not None:
        return Path(options.frames)
    options.paths.check(path.parent / first_name, f"{path}: image 1 file_name", base=path.parent)  # before a probe
    for base in (path.parent, path.parent / "images"):
        if (base / first_name).is_file():
            return base
    raise OmnibenchError(f"{path.parent / first_name} frame 0", "frame image not found (beside the COCO file or in "
                         "images/; give frames in a manifest)")
