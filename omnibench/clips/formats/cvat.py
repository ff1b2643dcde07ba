"""CVAT "for video 1.1" XML, read and write.

Structure (CVAT's video export)::

    <annotations>
      <version>1.1</version>
      <meta><task> <size>N</size> <start_frame>0</start_frame> <stop_frame>N-1</stop_frame>
             <original_size><width>W</width><height>H</height></original_size> ... </task></meta>
      <track id="0" label="car" [group_id="1"]>
        <box frame="0" outside="0" occluded="0" keyframe="1" xtl="..." ytl="..." xbr="..." ybr="...">
          <attribute name="...">...</attribute>
        </box> ...
      </track>
    </annotations>

Reading follows CVAT's track semantics: a track is present from its first box; between two
boxes the position is interpolated linearly (for ERP clips the short way round the seam);
a box with ``outside="1"`` ends the track until its next box; after the last box that is
not outside the track continues, unchanged, to the end of the task. ``frame`` is counted
from ``start_frame``. A box's ``rotation`` (degrees clockwise about its centre) is its
``angle_deg``, interpolated the short way round. Attributes ``ignore``, ``ignore_rule``,
``distance_m`` and ``subclass`` are read when present. Errors name the file and XML line. The writer stores every frame as a
keyframe (exact round trip, coordinates to 1e-2 px like CVAT) and closes each run of
frames with an ``outside`` box.

What CVAT has no place for is written in an ``<omnibench>`` element of ``<meta>`` (CVAT ignores
it): the frames (video or image folder, relative to the XML, with the folder's image pattern),
fps, projection, camera block (JSON), evaluated frames and exhaustive flag. A file written by ``clips convert`` therefore
reads back as it is, without a manifest; ``ReadOptions`` still override each fact.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

from omnibench import storage
from omnibench.camera.seam import Box, wrapped_dx
from omnibench.clips.classes import COMMON_LABELS, ClassMap
from omnibench.clips.formats.options import ReadOptions, assemble_clip, frameless_size, relative_path
from omnibench.clips.formats.xmltree import XmlNode, parse_xml
from omnibench.clips.groundtruth import GroundTruthBuilder
from omnibench.clips.model import IGNORE_RULES, Clip, ClipInfo, GroundTruthObject
from omnibench.clips.sources import VIDEO_SUFFIXES, AnnotationOnlySource, ImageListSource, VideoSource, open_source
from omnibench.errors import OmnibenchError


@dataclass(frozen=True)
class _Shape:
    frame: int
    box: Box
    outside: bool
    line: int
    ignore: bool
    ignore_rule: str
    distance_m: float | None
    subclass: str | None
    angle: float


def read_cvat(path: str | Path, options: ReadOptions | None = None) -> Clip:
    """Read a CVAT for video 1.1 XML file.

    Parameters
    ----------
    path : str or Path
        The XML file. Frames: ``options.frames``, else the only video or ``images/``
        folder beside the file.
    options : ReadOptions, optional
        ``fps`` (default: the video's), ``projection``, ``camera``, ``class_map``
        (default: common names), ``exhaustive``.

    Raises
    ------
    OmnibenchError
        ``<file>:LINE`` for malformed XML, a missing ``meta/task/size``, a box with
        missing or non-numeric coordinates or ``xbr < xtl``, a frame outside the task, an
        unknown label, two boxes of a track on one frame, or an unsupported shape.
    """
    options = options or ReadOptions()
    path = Path(path)
    root = parse_xml(path, "CVAT XML")
    if root.tag != "annotations":
        raise OmnibenchError(f"{path}:{root.line}", f"root element is <{root.tag}>, expected <annotations>")
    version = root.find("version")
    if version is not None and version.text.strip() != "1.1":
        raise OmnibenchError(f"{path}:{version.line}", f"CVAT format version {version.text.strip()!r}, expected 1.1")
    task = _task(root, path)
    num_frames = _int(_child_text(task, "size", path), f"{path}:{task.line}", "size")
    start = int(_child_text(task, "start_frame", path, "0"))
    size_node = task.find("original_size")
    extra = _extra(root, path)
    stated = None if size_node is None else (
        _int(_child_text(size_node, "width", path), f"{path}:{size_node.line}", "width"),
        _int(_child_text(size_node, "height", path), f"{path}:{size_node.line}", "height"))
    if options.without_frames is not None:
        source: VideoSource | ImageListSource = AnnotationOnlySource.numbered(
            num_frames, frameless_size(options, stated, f"{path}: original_size"), options.fps, str(path))
    else:
        source = _frames(path, options, extra)
    size = source.size if stated is None else stated
    projection = options.projection or extra.get("projection") or "perspective"
    if projection not in ("dual_fisheye", "equirect", "perspective"):
        raise OmnibenchError(f"{path}: meta.omnibench.projection", f"unknown projection {projection!r}")
    periodic_width = float(size[0]) if projection in ("dual_fisheye", "equirect") else None
    class_map = options.class_map or ClassMap(COMMON_LABELS, "CVAT class map")
    builder = GroundTruthBuilder(num_frames, periodic_width, size, duplicate_ids=options.duplicate_ids)
    for node in root.children:
        if node.tag == "image":
            raise OmnibenchError(f"{path}:{node.line}", "this is a CVAT for images file (<image>); export "
                                 "'CVAT for video 1.1'")
        if node.tag != "track":
            continue
        where = f"{path}:{node.line}"
        track_id = _int(node.attrs.get("id", ""), where, "track id")
        cls = class_map.canonical(node.attrs.get("label", ""), where)
        group = _int(node.attrs["group_id"], where, "group_id") if node.attrs.get("group_id") else 0
        shapes = _shapes(node, path, start, num_frames)
        if cls is None:
            continue
        for frame, shape, box, angle in _present(shapes, num_frames, periodic_width):
            builder.add(frame, GroundTruthObject(
                track_id, cls, box, distance_m=shape.distance_m,
                group_id=group or None, ignore=shape.ignore, ignore_rule=shape.ignore_rule,
                subclass=shape.subclass, angle_deg=angle), f"{path}:{shape.line} (track {track_id}, frame {frame + 1})")
    exhaustive = extra.get("exhaustive", "true") == "true" if options.exhaustive is None else options.exhaustive
    info = ClipInfo(
        clip_id=options.clip_id or _child_text(task, "name", path, path.stem),
        fps=options.frame_rate(_extra_float(extra, "fps", path) or source.fps, str(source.path)),
        frame_size=tuple(source.size), num_frames=num_frames, projection=projection,
        camera=dict(options.camera) or _extra_camera(extra, path),
        reference_size=size if size != tuple(source.size) else None,
        evaluated_frames=_extra_range(extra, path), exhaustive=exhaustive, has_track_ids=True, source=str(path),
    )
    return assemble_clip(info, source, path, builder.build(), warnings=builder.warnings(str(path)))


def write_cvat(path: str | Path, info: ClipInfo, ground_truth: Mapping[int, Iterable[GroundTruthObject]], *,
               frames: str | Path | None = None, frame_pattern: str | None = None) -> Path:
    """Write CVAT for video 1.1 XML: one ``<track>`` per track id, every frame a keyframe.

    Parameters
    ----------
    path : str or Path
        The XML file.
    info : ClipInfo
        The clip; what CVAT cannot hold goes into ``<meta><omnibench>`` (module docstring).
    ground_truth : mapping
        Objects per 0-based frame.
    frames : str or Path, optional
        The clip's video or image folder, recorded relative to the XML file.
    frame_pattern : str, optional
        Pattern of the images in an image folder.

    Raises
    ------
    OmnibenchError
        When the clip has no track ids (CVAT for video holds tracks only).
    """
    tracks: dict[int, list[tuple[int, GroundTruthObject]]] = {}
    for frame in sorted(ground_truth):
        for o in ground_truth[frame]:
            if o.track_id is None:
                raise OmnibenchError(str(path), "the clip has no track ids; CVAT for video stores tracks only "
                                     "(convert to coco or mot instead)")
            tracks.setdefault(o.track_id, []).append((frame, o))
    width, height = info.ref_size
    labels = sorted({o.cls for objs in ground_truth.values() for o in objs})
    out = ['<?xml version="1.0" encoding="utf-8"?>', "<annotations>", "  <version>1.1</version>", "  <meta>",
           "    <task>", f"      <name>{_escape(info.clip_id)}</name>", f"      <size>{info.num_frames}</size>",
           "      <mode>interpolation</mode>", "      <start_frame>0</start_frame>",
           f"      <stop_frame>{info.num_frames - 1}</stop_frame>", "      <labels>"]
    out += [f"        <label><name>{_escape(cls)}</name><type>rectangle</type></label>" for cls in labels]
    out += ["      </labels>", "      <original_size>", f"        <width>{width}</width>",
            f"        <height>{height}</height>", "      </original_size>", "    </task>"]
    out += _extra_xml(Path(path), info, frames, frame_pattern) + ["  </meta>"]
    for track_id in sorted(tracks):
        items = tracks[track_id]
        labels_of = {o.cls for _, o in items}
        if len(labels_of) > 1:
            raise OmnibenchError(str(path), f"track {track_id} changes class ({sorted(labels_of)}); CVAT tracks have one label")
        group = items[0][1].group_id
        out.append(f'  <track id="{track_id}" label={quoteattr(items[0][1].cls)} source="manual"'
                   + (f' group_id="{group}"' if group is not None else "") + ">")
        for k, (frame, o) in enumerate(items):
            out.append(_box_xml(frame, o, outside=False))
            next_frame = items[k + 1][0] if k + 1 < len(items) else None
            if next_frame != frame + 1 and frame + 1 < info.num_frames:
                out.append(_box_xml(frame + 1, o, outside=True))
        out.append("  </track>")
    out.append("</annotations>")
    return storage.write_text(path, "\n".join(out) + "\n")


def _box_xml(frame: int, o: GroundTruthObject, outside: bool) -> str:
    b = o.box
    attrs = []
    if o.ignore:
        attrs.append('<attribute name="ignore">true</attribute>')
        if o.ignore_rule != "region":
            attrs.append(f'<attribute name="ignore_rule">{o.ignore_rule}</attribute>')
    if o.distance_m is not None:
        attrs.append(f'<attribute name="distance_m">{o.distance_m:.3f}</attribute>')
    if o.subclass is not None:
        attrs.append(f"<attribute name=\"subclass\">{_escape(o.subclass)}</attribute>")
    head = (f'    <box frame="{frame}" outside="{int(outside)}" occluded="0" keyframe="1" xtl="{b.x:.2f}" '
            f'ytl="{b.y:.2f}" xbr="{b.x + b.w:.2f}" ybr="{b.y + b.h:.2f}" z_order="0"'
            + (f' rotation="{o.angle_deg:.2f}"' if o.angle_deg else ""))
    return head + (">" + "".join(attrs) + "</box>" if attrs else "></box>")


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _task(root: XmlNode, path: Path) -> XmlNode:
    meta = root.find("meta")
    task = None
    if meta is not None:
        task = meta.find("task") or meta.find("job")
    if task is None:
        raise OmnibenchError(f"{path}:{root.line}", "missing <meta><task> (or <job>) with the frame count <size>")
    return task


def _child_text(node: XmlNode, tag: str, path: Path, default: str | None = None) -> str:
    child = node.find(tag)
    if child is None:
        if default is not None:
            return default
        raise OmnibenchError(f"{path}:{node.line}", f"<{node.tag}> lacks <{tag}>")
    return child.text.strip()


def _int(text: str, where: str, name: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise OmnibenchError(where, f"{name} {text!r} is not an integer") from None


def _float(attrs: dict[str, str], key: str, where: str) -> float:
    try:
        return float(attrs[key])
    except KeyError:
        raise OmnibenchError(where, f"box lacks {key}") from None
    except ValueError:
        raise OmnibenchError(where, f"box {key}={attrs[key]!r} is not a number") from None


def _shapes(track: XmlNode, path: Path, start: int, num_frames: int) -> list[_Shape]:
    shapes: dict[int, _Shape] = {}
    for node in track.children:
        where = f"{path}:{node.line}"
        if node.tag != "box":
            raise OmnibenchError(where, f"unsupported track shape <{node.tag}> (only <box>)")
        frame = _int(node.attrs.get("frame", ""), where, "frame") - start
        if not 0 <= frame < num_frames:
            raise OmnibenchError(where, f"frame {frame + start} is outside the task (0..{num_frames - 1})")
        if frame in shapes:
            raise OmnibenchError(where, f"second box of track {track.attrs.get('id')} on frame {frame + 1}")
        xtl, ytl, xbr, ybr = (_float(node.attrs, k, where) for k in ("xtl", "ytl", "xbr", "ybr"))
        attrs = {a.attrs.get("name", ""): a.text.strip() for a in node.findall("attribute")}
        try:
            distance = float(attrs["distance_m"]) if attrs.get("distance_m") else None
        except ValueError:
            raise OmnibenchError(where, f"distance_m {attrs['distance_m']!r} is not a number") from None
        rule = attrs.get("ignore_rule", "region")
        if rule not in IGNORE_RULES:
            raise OmnibenchError(where, f"ignore_rule {rule!r} is not one of {', '.join(IGNORE_RULES)}")
        shapes[frame] = _Shape(frame, Box(xtl, ytl, xbr - xtl, ybr - ytl), node.attrs.get("outside", "0") == "1",
                               node.line, attrs.get("ignore", "false").lower() in ("true", "1"), rule, distance,
                               attrs.get("subclass") or None,
                               _float(node.attrs, "rotation", where) if "rotation" in node.attrs else 0.0)
    return [shapes[f] for f in sorted(shapes)]


def _present(shapes: list[_Shape], num_frames: int, periodic_width: float | None
             ) -> Iterable[tuple[int, _Shape, Box, float]]:
    """``(frame, shape, box, angle)`` for every frame the track is inside the image (interpolated between boxes;
    the rotation the short way round)."""
    for k, shape in enumerate(shapes):
        if shape.outside:
            continue
        yield shape.frame, shape, shape.box, shape.angle
        nxt = shapes[k + 1] if k + 1 < len(shapes) else None
        stop = nxt.frame if nxt is not None else num_frames
        turn = 0.0 if nxt is None else (nxt.angle - shape.angle + 180.0) % 360.0 - 180.0
        for f in range(shape.frame + 1, stop):
            if nxt is None:
                yield f, shape, shape.box, shape.angle
            else:
                t = (f - shape.frame) / (nxt.frame - shape.frame)
                yield f, shape, _interpolate(shape.box, nxt.box, t, periodic_width), shape.angle + t * turn


def _interpolate(a: Box, b: Box, t: float, periodic_width: float | None) -> Box:
    """Linear interpolation of the box corners; x the short way round the seam when periodic."""
    dx = wrapped_dx(b.x, a.x, periodic_width)
    return Box(a.x + t * dx, a.y + t * (b.y - a.y), a.w + t * (b.w - a.w), a.h + t * (b.h - a.h))


def _extra_xml(path: Path, info: ClipInfo, frames: str | Path | None, frame_pattern: str | None) -> list[str]:
    """The ``<omnibench>`` element: the facts of ``info`` that CVAT has no place for."""
    items = {"fps": repr(float(info.fps)), "projection": info.projection,
             "camera": json.dumps(dict(info.camera), sort_keys=True),
             "exhaustive": "true" if info.exhaustive else "false"}
    if frames is not None:
        items["frames"] = relative_path(frames, path.parent)
    if frame_pattern:
        items["frame_pattern"] = frame_pattern
    if info.evaluated_frames:
        items["evaluated_frames"] = f"{info.evaluated_frames[0]} {info.evaluated_frames[1]}"
    return ["    <omnibench>", *(f"      <{k}>{_escape(v)}</{k}>" for k, v in items.items()), "    </omnibench>"]


def _extra(root: XmlNode, path: Path) -> dict[str, str]:
    meta = root.find("meta")
    node = meta.find("omnibench") if meta is not None else None
    return {} if node is None else {c.tag: c.text.strip() for c in node.children}


def _extra_float(extra: dict[str, str], key: str, path: Path) -> float | None:
    if not extra.get(key):
        return None
    try:
        return float(extra[key])
    except ValueError:
        raise OmnibenchError(f"{path}: meta.omnibench.{key}", f"not a number: {extra[key]!r}") from None


def _extra_camera(extra: dict[str, str], path: Path) -> dict:
    try:
        camera = json.loads(extra.get("camera") or "{}")
    except json.JSONDecodeError:
        raise OmnibenchError(f"{path}: meta.omnibench.camera", "malformed JSON") from None
    if not isinstance(camera, dict):
        raise OmnibenchError(f"{path}: meta.omnibench.camera", "must be a JSON object")
    return camera


def _extra_range(extra: dict[str, str], path: Path) -> tuple[int, int] | None:
    if not extra.get("evaluated_frames"):
        return None
    try:
        start, stop = (int(v) for v in extra["evaluated_frames"].split())
    except ValueError:
        raise OmnibenchError(f"{path}: meta.omnibench.evaluated_frames",
                             f"expected two integers, got {extra['evaluated_frames']!r}") from None
    return start, stop


def _frames(path: Path, options: ReadOptions, extra: dict[str, str]):
    if options.frames is not None:
        return open_source(options.frames, options.frame_pattern, options.fps, options.numbering)
    if extra.get("frames"):
        frames = options.paths.check(path.parent / extra["frames"], f"{path}: meta.omnibench.frames", base=path.parent)
        return open_source(frames, options.frame_pattern or extra.get("frame_pattern"), options.fps,
                           options.numbering)
    candidates = sorted(p for p in path.parent.iterdir() if p.suffix.lower() in VIDEO_SUFFIXES)
    if (path.parent / "images").is_dir():
        candidates.append(path.parent / "images")
    if len(candidates) != 1:
        raise OmnibenchError(str(path), "cannot find the frames: not exactly one video or images/ folder beside it "
                             "(give frames in a manifest)")
    return open_source(candidates[0], options.frame_pattern, options.fps, options.numbering)
