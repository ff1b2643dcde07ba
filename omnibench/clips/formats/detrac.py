"""UA-DETRAC XML (one file per sequence), read only.

Structure (the DETRAC-Train/Test-Annotations-XML files)::

    <sequence name="MVI_20011">
      <sequence_attribute camera_state="unstable" sence_weather="sunny"/>
      <ignored_region>
        <box left="778.75" top="24.75" width="181.75" height="63.5"/>
      </ignored_region>
      <frame density="7" num="1">
        <target_list>
          <target id="1">
            <box left="592.75" top="378.8" width="160.05" height="162.2"/>
            <attribute orientation="18.488" speed="6.859" trajectory_length="5" truncation_ratio="0.1"
                       vehicle_type="car" color="Silver"/>
            <occlusion>
              <region_overlap occlusion_id="2" occlusion_status="1" left="..." top="..." width="..." height="..."/>
            </occlusion>
          </target> ...
        </target_list>
      </frame> ...
    </sequence>

Mapping onto the clip model:

* ``<frame num>`` is 1-based; the clip has as many frames as its image folder (``img00001.jpg``, ...). Frames
  after the last ``<frame>`` element are not annotated, so they are not scored (the evaluated range ends there);
  an XML longer than its frames is read with a frame range (``ReadOptions.frame_range``), whose rows outside it
  are not read. In a sampled image set (frame numbers from the file names) ``num`` is the file number.
* ``vehicle_type`` (``car``, ``bus``, ``van``, ``others``) goes through the class map (default:
  every type is a ``vehicle``) and is kept as ``subclass``.
* Each ``<ignored_region>`` box is an ignored object without identity in every frame of the clip
  (``ignore_rule="region"``): a prediction matched to it or whose centre lies inside it is
  neither a true nor a false positive.
* Visibility (RECON; DETRAC gives the truncated fraction and the occluding boxes separately):
  ``(1 - truncation_ratio) * (1 - occluded)``, ``occluded`` being the fraction of the target box
  covered by the union of its ``region_overlap`` boxes.
* Frame rate: DETRAC sequences are recorded at 25 fps (the default; ``ReadOptions.fps`` overrides).

Errors name the file and XML line.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from omnibench.camera.seam import Box
from omnibench.clips.classes import COMMON_LABELS, ClassMap
from omnibench.clips.formats.options import ReadOptions, assemble_clip, dropped_rows_warning, frame_of, frameless_size
from omnibench.clips.formats.xmltree import XmlNode, parse_xml
from omnibench.clips.groundtruth import GroundTruthBuilder
from omnibench.clips.model import Clip, ClipInfo, GroundTruthObject
from omnibench.clips.sources import AnnotationOnlySource, ImageListSource, VideoSource, open_source
from omnibench.errors import OmnibenchError

DETRAC_FPS = 25.0
"""Frame rate of the UA-DETRAC recordings."""

DETRAC_LABELS: dict[str, str | None] = {**COMMON_LABELS, "others": "vehicle"}
"""Default class map: DETRAC's ``vehicle_type`` values (``car``, ``bus``, ``van``, ``others``) are vehicles."""

IGNORED_REGION = "ignored_region"
"""``subclass`` of the ignored objects made from ``<ignored_region>`` boxes."""


_ROOT_SEQUENCE = re.compile(rb"(?:\xef\xbb\xbf)?\s*(?:<\?xml[^>]*\?>)?\s*(?:<!--.*?-->\s*)*<sequence[\s>/]", re.S)


def is_detrac_xml(path: Path) -> bool:
    """Whether ``path`` is an XML file whose root element is ``<sequence>`` (read from its first 4 KiB)."""
    if path.suffix.lower() != ".xml" or not path.is_file():
        return False
    with path.open("rb") as fh:
        head = fh.read(4096)
    return _ROOT_SEQUENCE.match(head) is not None


def read_detrac(path: str | Path, options: ReadOptions | None = None) -> Clip:
    """Read a UA-DETRAC sequence XML file.

    Parameters
    ----------
    path : str or Path
        The XML file. Frames: ``options.frames``, else a folder beside the file named like the
        sequence (``MVI_20011/``), like the file's stem, or ``images/``.
    options : ReadOptions, optional
        ``fps`` (default 25), ``projection`` (default perspective), ``camera``, ``class_map``
        (default: every vehicle type is a vehicle), ``exhaustive`` (default True).

    Raises
    ------
    OmnibenchError
        ``<file>:LINE`` for malformed XML, a root other than ``<sequence>``, a frame outside the
        image sequence, a box with a missing or non-numeric coordinate, an unknown vehicle type,
        a bad truncation ratio or a target id twice in one frame.
    """
    options = options or ReadOptions()
    path = Path(path)
    root = parse_xml(path, "UA-DETRAC XML")
    if root.tag != "sequence":
        raise OmnibenchError(f"{path}:{root.line}", f"root element is <{root.tag}>, expected <sequence>")
    name = root.attrs.get("name") or path.stem
    source = _frames(path, name, options, root)
    num_frames = len(source)
    projection = options.projection or "perspective"
    periodic_width = float(source.size[0]) if projection in ("dual_fisheye", "equirect") else None
    class_map = options.class_map or ClassMap(DETRAC_LABELS, "UA-DETRAC class map")
    builder = GroundTruthBuilder(num_frames, periodic_width, tuple(source.size), duplicate_ids=options.duplicate_ids)
    regions = [(_box(b, path), b.line) for node in root.findall("ignored_region") for b in node.findall("box")]
    last = -1  # the last frame the XML declares (a <frame> element, with or without targets)
    dropped, first_dropped = 0, None
    for node in root.findall("frame"):
        where = f"{path}:{node.line}"
        number = _int(node.attrs.get("num", ""), where, "frame num")
        targets = node.find("target_list")
        listed = targets.findall("target") if targets is not None else []
        frame = frame_of(source, number)
        if frame is None:  # a sampled image set without this frame's image
            dropped, first_dropped = dropped + len(listed), first_dropped or number
            continue
        if not options.kept(frame):
            continue
        if not 0 <= frame < num_frames:
            raise OmnibenchError(where, f"frame num {number} is outside the image sequence (1..{num_frames}); "
                                 f"to score only the frames present give --frame-range 1-{num_frames} (clips add) "
                                 f"or frame_range: [1, {num_frames}] in the manifest")
        last = max(last, frame)
        for target in listed:
            obj = _target(target, path, class_map)
            if obj is not None:
                builder.add(frame, obj, f"{path}:{target.line} (target {obj.track_id}, frame {frame + 1})")
    for frame in range(num_frames):
        for box, line in regions:
            builder.add(frame, GroundTruthObject(None, "other", box, ignore=True, ignore_rule="region",
                                                 subclass=IGNORED_REGION), f"{path}:{line} (ignored region)")
    info = ClipInfo(
        clip_id=options.clip_id or name, fps=options.fps or source.fps or DETRAC_FPS, frame_size=tuple(source.size),
        num_frames=num_frames, projection=projection, camera=dict(options.camera),
        evaluated_frames=(0, last + 1) if 0 <= last < num_frames - 1 else None,
        exhaustive=True if options.exhaustive is None else options.exhaustive, has_track_ids=True, source=str(path),
    )
    warnings = (*builder.warnings(str(path)), *dropped_rows_warning(str(path), dropped, first_dropped))
    return assemble_clip(info, source, path, builder.build(), warnings=warnings)


def _target(node: XmlNode, path: Path, class_map: ClassMap) -> GroundTruthObject | None:
    where = f"{path}:{node.line}"
    track_id = _int(node.attrs.get("id", ""), where, "target id")
    box_node = node.find("box")
    if box_node is None:
        raise OmnibenchError(where, f"target {track_id} lacks <box>")
    box = _box(box_node, path)
    attrs = node.find("attribute")
    attr = attrs.attrs if attrs is not None else {}
    vehicle_type = attr.get("vehicle_type", "")
    cls = class_map.canonical(vehicle_type, f"{path}:{attrs.line if attrs is not None else node.line}")
    if cls is None:
        return None
    truncation = _number(attr, "truncation_ratio", where, 0.0)
    if not 0.0 <= truncation <= 1.0:
        raise OmnibenchError(where, f"truncation_ratio {truncation!r} outside [0, 1]")
    occlusion = node.find("occlusion")
    covers = [_box(r, path) for r in occlusion.findall("region_overlap")] if occlusion is not None else []
    visibility = (1.0 - truncation) * (1.0 - covered_fraction(box, covers))
    return GroundTruthObject(track_id, cls, box, visibility=float(min(max(visibility, 0.0), 1.0)),
                             subclass=vehicle_type or None)


def covered_fraction(box: Box, covers: list[Box]) -> float:
    """Fraction of ``box``'s area covered by the union of the ``covers`` boxes (exact, by coordinate compression)."""
    area = box.w * box.h
    if area <= 0 or not covers:
        return 0.0
    x0, y0, x1, y1 = box.x, box.y, box.x + box.w, box.y + box.h
    clipped = [(max(x0, c.x), max(y0, c.y), min(x1, c.x + c.w), min(y1, c.y + c.h)) for c in covers]
    clipped = [c for c in clipped if c[2] > c[0] and c[3] > c[1]]
    if not clipped:
        return 0.0
    xs = np.unique([v for c in clipped for v in (c[0], c[2])])
    ys = np.unique([v for c in clipped for v in (c[1], c[3])])
    cx, cy = (xs[:-1] + xs[1:]) / 2.0, (ys[:-1] + ys[1:]) / 2.0
    covered = np.zeros((len(cy), len(cx)), dtype=bool)
    for a, b, c, d in clipped:
        covered |= ((cx > a) & (cx < c))[None, :] & ((cy > b) & (cy < d))[:, None]
    cell = np.diff(ys)[:, None] * np.diff(xs)[None, :]
    return float(min(1.0, (cell * covered).sum() / area))


def _box(node: XmlNode, path: Path) -> Box:
    where = f"{path}:{node.line}"
    values = []
    for key in ("left", "top", "width", "height"):
        if key not in node.attrs:
            raise OmnibenchError(where, f"<{node.tag}> lacks {key}")
        values.append(_number(node.attrs, key, where, None))
    return Box(*values)


def _number(attrs: dict[str, str], key: str, where: str, default: float | None) -> float:
    if key not in attrs and default is not None:
        return default
    try:
        return float(attrs[key])
    except ValueError:
        raise OmnibenchError(where, f"{key}={attrs[key]!r} is not a number") from None


def _int(text: str, where: str, name: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise OmnibenchError(where, f"{name} {text!r} is not an integer") from None


def _frames(path: Path, name: str, options: ReadOptions, root: XmlNode) -> VideoSource | ImageListSource:
    if options.without_frames is not None:
        last = max((_int(node.attrs.get("num", ""), f"{path}:{node.line}", "frame num")
                    for node in root.findall("frame")), default=0)
        if last < 1:
            raise OmnibenchError(str(path), "no <frame> with a positive num: the frame count is unknown")
        return AnnotationOnlySource.numbered(last, frameless_size(options, None, str(path)), options.fps, str(path))
    if options.frames is not None:
        return open_source(options.frames, options.frame_pattern, options.fps, options.numbering)
    for candidate in (path.parent / name, path.parent / path.stem, path.parent / "images"):
        if candidate.is_dir():
            where = f"{path}: sequence name" if candidate == path.parent / name else str(path)
            return open_source(options.paths.check(candidate, where, base=path.parent), options.frame_pattern,
                               options.fps, options.numbering)
    raise OmnibenchError(str(path), f"cannot find the frames: no folder {name}/, {path.stem}/ or images/ beside it "
                         "(give frames in a manifest)")
