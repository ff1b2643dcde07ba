"""Pascal VOC XML (one file per image), read and write (``docs/formats.md``).

Layout::

    folder/
      Annotations/000000.xml ...  # one per image, same stem as the image
      JPEGImages/000000.jpg ...   # the frames, numbered (or images/, the XML <path>, or options.frames)

Each file is ``<annotation>`` with ``<filename>``, ``<size><width/><height/></size>`` and
one ``<object>`` per box: ``<name>``, ``<truncated>``, ``<difficult>``, ``<bndbox>`` with
``xmin ymin xmax ymax``. VOC coordinates are 1-based inclusive pixel indices, so the box is
``x = xmin − 1``, ``w = xmax − xmin + 1`` (the pixel-edge convention of
``docs/internals.md``). ``difficult = 1`` marks a do-not-care object (``ignore``).
RECON: ``truncated = 1`` (VOC: a significant part of the object lies outside the box) is
read as visibility 0.5, and the writer writes ``truncated = 1`` for any visibility below 1.
An annotation whose ``size`` (when not 0) differs from the frames is an error, as is an XML
file of no frame image; a frame without an XML file is an error unless
``options.unlabelled_empty``. Names go through the class map (default: common names such
as ``person``, ``car``). VOC has no track ids (frame-level statistics only) and no frame
rate (30 unless the manifest says otherwise). XML is read with the hardened
:func:`~omnibench.clips.formats.xmltree.parse_xml`; errors name ``<file>:LINE``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from xml.sax.saxutils import escape

from omnibench import storage
from omnibench.camera.seam import Box
from omnibench.clips.classes import COMMON_LABELS, ClassMap
from omnibench.clips.formats.options import ReadOptions, assemble_clip, frameless_size, relative_path
from omnibench.clips.formats.xmltree import XmlNode, parse_xml
from omnibench.clips.groundtruth import GroundTruthBuilder
from omnibench.clips.model import Clip, ClipInfo, ClipInput, GroundTruthObject
from omnibench.clips.sources import AnnotationOnlySource, ImageFolderSource, ImageListSource, annotation_order
from omnibench.errors import OmnibenchError

#: Visibility given to a ``truncated`` object (RECON, module docstring).
TRUNCATED_VISIBILITY = 0.5


def is_voc_folder(path: Path) -> bool:
    """True for a folder with an ``Annotations/`` subfolder."""
    return (path / "Annotations").is_dir()


def read_voc(path: str | Path, options: ReadOptions | None = None) -> Clip:
    """Read a Pascal VOC folder (module docstring) as one clip, frame ``i`` = the ``i``-th numbered image.

    Raises
    ------
    OmnibenchError
        ``<file>:LINE`` for malformed XML, a root other than ``<annotation>``, an object
        without ``name`` or ``bndbox``, a non-numeric or inverted box, a size that differs
        from the frames, an unknown label; ``<file>`` for an XML of no image or a frame
        without XML (unless unlabelled frames are empty).
    """
    options = options or ReadOptions()
    folder = Path(path)
    annotations = folder / "Annotations"
    if not annotations.is_dir():
        raise OmnibenchError(str(folder), "not a VOC folder: no Annotations/ subfolder")
    xml_files = sorted(annotations.glob("*.xml"))
    source = _frames(folder, xml_files, options)
    size = source.size
    projection = options.projection or "perspective"
    class_map = options.class_map or ClassMap(COMMON_LABELS, "VOC class map")
    builder = GroundTruthBuilder(len(source), float(size[0]) if projection in ("dual_fisheye", "equirect") else None,
                                 size)
    stems = {f.stem: i for i, f in enumerate(source.files)}
    for xml_file in xml_files:
        if xml_file.stem not in stems:
            raise OmnibenchError(str(xml_file), f"annotation of no frame image (no {xml_file.stem}.* in {source.path})")
    for i, image in enumerate(source.files):
        xml_file = annotations / f"{image.stem}.xml"
        if not xml_file.is_file():
            if options.unlabelled_empty:
                continue
            raise OmnibenchError(str(xml_file), f"annotation missing for frame {i + 1} ({image.name}); set "
                                 "unlabelled_frames: empty in the manifest if unlabelled frames have no objects")
        root = _root(xml_file)
        _check_size(root, xml_file, size)
        for node in root.findall("object"):
            where = f"{xml_file}:{node.line}"
            obj = _object(node, class_map, where)
            if obj is not None:
                builder.add(i, obj, where)
    info = ClipInfo(
        clip_id=options.clip_id or folder.resolve().name, fps=options.frame_rate(None, str(source.path)), frame_size=size,
        num_frames=len(source), projection=projection, camera=dict(options.camera),
        exhaustive=True if options.exhaustive is None else options.exhaustive, has_track_ids=False,
        source=str(folder),
    )
    inputs = [ClipInput("annotation", f) for f in xml_files]
    return assemble_clip(info, source, annotations, builder.build(), inputs=inputs)


def write_voc(folder: str | Path, info: ClipInfo, ground_truth: Mapping[int, Iterable[GroundTruthObject]], *,
              image_files: Sequence[Path]) -> Path:
    """Write ``Annotations/<image stem>.xml`` for every frame; ``<path>`` names the image relative to the XML.

    Returns
    -------
    Path
        The ``Annotations`` folder.
    """
    annotations = Path(folder) / "Annotations"
    files = [Path(f) for f in image_files]
    if len(files) != info.num_frames:
        raise OmnibenchError(str(folder), f"{len(files)} images for {info.num_frames} frames")
    width, height = info.ref_size
    for i, image in enumerate(files):
        parts = [f"<annotation>\n  <folder>{escape(image.parent.name)}</folder>\n"
                 f"  <filename>{escape(image.name)}</filename>\n"
                 f"  <path>{escape(relative_path(image.resolve(), annotations.resolve()))}</path>\n"
                 f"  <size><width>{width}</width><height>{height}</height><depth>3</depth></size>\n"]
        for o in ground_truth.get(i, ()):
            b = o.box
            parts.append(
                f"  <object><name>{o.cls}</name><truncated>{int(o.visibility < 1.0)}</truncated>"
                f"<difficult>{int(o.ignore)}</difficult><bndbox><xmin>{b.x + 1:.3f}</xmin><ymin>{b.y + 1:.3f}</ymin>"
                f"<xmax>{b.x + b.w:.3f}</xmax><ymax>{b.y + b.h:.3f}</ymax></bndbox></object>\n")
        parts.append("</annotation>\n")
        storage.write_text(annotations / f"{image.stem}.xml", "".join(parts))
    return annotations


def _root(path: Path) -> XmlNode:
    root = parse_xml(path, "VOC XML")
    if root.tag != "annotation":
        raise OmnibenchError(f"{path}:{root.line}", f"root element is <{root.tag}>, expected <annotation>")
    return root


def _frames(folder: Path, xml_files: list[Path], options: ReadOptions) -> ImageListSource:
    if options.without_frames is not None:
        return AnnotationOnlySource(annotation_order(xml_files), frameless_size(options, None, str(folder)),
                                    options.fps, str(folder / "Annotations"))
    if options.frames is not None:
        return ImageFolderSource(options.frames, options.frame_pattern, numbering=options.numbering)
    for name in ("JPEGImages", "images"):
        if (folder / name).is_dir():
            return ImageFolderSource(folder / name, options.frame_pattern, numbering=options.numbering)
    if xml_files:
        node = _root(xml_files[0]).find("path")
        if node is not None and node.text.strip():
            image = Path(node.text.strip())
            image = image if image.is_absolute() else xml_files[0].parent / image
            if image.parent.is_dir():
                images = options.paths.check(image.parent, f"{xml_files[0]}: path", base=folder)
                return ImageFolderSource(images, options.frame_pattern, numbering=options.numbering)
    raise OmnibenchError(str(folder), "no frame images: expected JPEGImages/ or images/, an XML <path>, or frames "
                         "in a manifest")


def _number(node: XmlNode, tag: str, where: str) -> float:
    child = node.find(tag)
    if child is None:
        raise OmnibenchError(f"{where}", f"<{node.tag}> has no <{tag}>")
    try:
        value = float(child.text.strip())
    except ValueError:
        raise OmnibenchError(f"{where.rsplit(':', 1)[0]}:{child.line}",
                             f"<{tag}> must be a number, got {child.text.strip()!r}") from None
    if not math.isfinite(value):
        raise OmnibenchError(f"{where.rsplit(':', 1)[0]}:{child.line}", f"<{tag}> must be finite")
    return value


def _check_size(root: XmlNode, path: Path, size: tuple[int, int]) -> None:
    node = root.find("size")
    if node is None:
        return
    where = f"{path}:{node.line}"
    width, height = _number(node, "width", where), _number(node, "height", where)
    if (width, height) != (0, 0) and (width, height) != (float(size[0]), float(size[1])):
        raise OmnibenchError(where, f"size {width:g}x{height:g} differs from the frames' {size[0]}x{size[1]}")


def _flag(node: XmlNode, tag: str, where: str) -> bool:
    child = node.find(tag)
    if child is None or not child.text.strip():
        return False
    if child.text.strip() not in ("0", "1"):
        raise OmnibenchError(f"{where.rsplit(':', 1)[0]}:{child.line}", f"<{tag}> must be 0 or 1, got "
                             f"{child.text.strip()!r}")
    return child.text.strip() == "1"


def _object(node: XmlNode, class_map: ClassMap, where: str) -> GroundTruthObject | None:
    name = node.find("name")
    if name is None or not name.text.strip():
        raise OmnibenchError(where, "<object> has no <name>")
    cls = class_map.canonical(name.text.strip(), where)
    bndbox = node.find("bndbox")
    if bndbox is None:
        raise OmnibenchError(where, "<object> has no <bndbox>")
    box_where = f"{where.rsplit(':', 1)[0]}:{bndbox.line}"
    xmin, ymin, xmax, ymax = (_number(bndbox, tag, box_where) for tag in ("xmin", "ymin", "xmax", "ymax"))
    if xmax < xmin - 1 or ymax < ymin - 1:
        raise OmnibenchError(box_where, f"inverted box: xmin {xmin:g} ymin {ymin:g} xmax {xmax:g} ymax {ymax:g}")
    truncated, difficult = _flag(node, "truncated", where), _flag(node, "difficult", where)
    if cls is None:
        return None
    return GroundTruthObject(None, cls, Box(xmin - 1.0, ymin - 1.0, xmax - xmin + 1.0, ymax - ymin + 1.0),
                             visibility=TRUNCATED_VISIBILITY if truncated else 1.0, ignore=difficult)
