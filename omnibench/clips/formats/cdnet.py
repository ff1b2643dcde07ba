"""CDnet 2012/2014 video folders: frames, per-pixel labels, ROI, temporal ROI, derived objects.

Layout (changedetection.net; ``docs/formats.md``)::

    input/in000001.jpg ...         frames, 1-based numbers
    groundtruth/gt000001.png ...   labels: 0 static, 50 shadow, 85 outside ROI, 170 unknown, 255 motion
    ROI.bmp                        region of interest (non-zero = evaluated)
    temporalROI.txt                "first last": 1-based inclusive range of scored frames

The temporal ROI ``470 1700`` becomes ``evaluated_frames = (469, 1700)`` (0-based,
half-open). Label masks are read lazily per frame. CDnet has no object boxes: object ground
truth is derived from the 8-connected components of the motion label (255) in each scored
frame, keeping components of at least ``min_object_area_px`` pixels; the objects have no
identities (``has_track_ids`` False: identity metrics and object-level rates are off) and the class the class map
gives the motion label (key ``255``, e.g. ``vehicle`` for "highway"). The camera is a
perspective camera without ground calibration, so distances stay unknown.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from omnibench.camera.seam import Box
from omnibench.clips.classes import ClassMap
from omnibench.clips.formats.options import ReadOptions, assemble_clip
from omnibench.clips.groundtruth import GroundTruthBuilder
from omnibench.clips.labels import LabelFolder, check_size, read_gray
from omnibench.clips.model import Clip, ClipInfo, ClipInput, GroundTruthObject
from omnibench.clips.sources import ImageFolderSource
from omnibench.errors import OmnibenchError

MOTION = 255
LABEL_PATTERN = "gt%06d.png"


def is_cdnet_folder(path: Path) -> bool:
    """True if ``path`` has the CDnet ``input/`` and ``groundtruth/`` folders."""
    return (path / "input").is_dir() and (path / "groundtruth").is_dir()


def read_cdnet(path: str | Path, options: ReadOptions | None = None) -> Clip:
    """Read a CDnet video folder.

    Parameters
    ----------
    path : str or Path
        The folder (``input/``, ``groundtruth/``, ``ROI.bmp``, ``temporalROI.txt``).
    options : ReadOptions, optional
        ``class_map`` says what the motion label ``255`` is (default ``other``; null = no objects);
        ``fps`` (CDnet folders do not record it; default 30, used only for time axes);
        ``min_object_area_px``; ``projection`` (default perspective) and ``camera``.

    Raises
    ------
    OmnibenchError
        For a missing folder or file, a gap in the frame numbers, a malformed
        ``temporalROI.txt``, an ROI or label mask of the wrong size, a label value that
        is not a CDnet code, or a label count different from the frame count.
    """
    options = options or ReadOptions()
    folder = Path(path)
    if not is_cdnet_folder(folder):
        raise OmnibenchError(str(folder), "not a CDnet folder (needs input/ and groundtruth/)")
    source = ImageFolderSource(folder / "input", options.frame_pattern or "in*.jpg", options.frame_rate(None, str(folder / "input")),
                               options.numbering)
    size = source.size
    num_frames = len(source)
    labels_folder = folder / "groundtruth"
    label_count = sum(1 for p in labels_folder.iterdir() if p.suffix.lower() == ".png")
    if label_count != num_frames:
        raise OmnibenchError(str(labels_folder), f"frame count mismatch: {label_count} label images for "
                             f"{num_frames} frames in {folder / 'input'}")
    labels = LabelFolder(labels_folder, size, num_frames, LABEL_PATTERN, first_number=1)
    roi = _roi(folder / "ROI.bmp", size)
    evaluated = _temporal_roi(folder / "temporalROI.txt", num_frames)
    class_map = options.class_map or ClassMap({str(MOTION): "other"}, "CDnet class map")
    cls = class_map.canonical(str(MOTION), f"{folder}: class map (motion label {MOTION})")
    info = ClipInfo(
        clip_id=options.clip_id or folder.name, fps=float(source.fps), frame_size=size, num_frames=num_frames,
        projection=options.projection or "perspective", camera=dict(options.camera), evaluated_frames=evaluated,
        exhaustive=True if options.exhaustive is None else options.exhaustive, has_track_ids=False,
        source=str(folder),
    )
    builder = GroundTruthBuilder(num_frames, size[0] if info.periodic else None)
    start, stop = info.scored_range
    for i in range(start, stop) if cls is not None else ():
        for box in motion_boxes(labels(i), options.min_object_area_px):
            builder.add(i, GroundTruthObject(None, cls, box), f"{labels.path_of(i)} frame {i + 1}")
    inputs = [ClipInput("annotation", folder / "temporalROI.txt"), ClipInput("ROI image", folder / "ROI.bmp")]
    return assemble_clip(info, source, folder, builder.build(), label_mask=labels, roi=roi,
                         inputs=[item for item in inputs if item.path.exists()])


def motion_boxes(label_mask: np.ndarray, min_area_px: int) -> list[Box]:
    """Boxes of the 8-connected components of the motion label with at least ``min_area_px`` pixels."""
    import cv2  # imported where used: reading other formats (omnibench evaluate) does not load OpenCV

    count, _, stats, _ = cv2.connectedComponentsWithStats((label_mask == MOTION).astype(np.uint8), connectivity=8)
    keep = stats[1:][stats[1:, cv2.CC_STAT_AREA] >= min_area_px]
    return [Box(float(x), float(y), float(w), float(h)) for x, y, w, h, _ in keep.tolist()]


def _roi(path: Path, size: tuple[int, int]) -> np.ndarray | None:
    if not path.exists():
        return None
    roi = read_gray(path, str(path), "ROI mask")
    check_size(roi, size, str(path), "ROI mask")
    return roi


def _temporal_roi(path: Path, num_frames: int) -> tuple[int, int] | None:
    """``first last`` (1-based inclusive) -> ``(first - 1, last)`` (0-based half-open)."""
    if not path.exists():
        return None
    parts = path.read_text(encoding="utf-8").split()
    try:
        first, last = (int(p) for p in parts)
    except ValueError:
        raise OmnibenchError(f"{path}:1", f"expected two frame numbers 'first last', got {' '.join(parts)!r}") from None
    if not 1 <= first <= last <= num_frames:
        raise OmnibenchError(f"{path}:1", f"temporal ROI {first}..{last} is not inside the frames 1..{num_frames}")
    return first - 1, last
