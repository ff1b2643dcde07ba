"""What a reader of a foreign format needs besides the annotation itself.

MOTChallenge, CDnet, COCO, CVAT, YOLO and VOC files do not say everything the clip model needs
(projection, camera height, class meanings, whether the annotation is exhaustive); a clip
manifest (``annotations/*.yaml``) or the caller supplies the rest through
:class:`ReadOptions`. :func:`assemble_clip` then checks the frames against the
annotation and builds the :class:`~omnibench.clips.model.Clip` the same way for every format.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from omnibench.clips.classes import ClassMap
from omnibench.clips.distances import with_ground_distances
from omnibench.clips.formats.paths import PathRule
from omnibench.clips.groundtruth import DuplicateIds
from omnibench.clips.labels import LabelFolder
from omnibench.clips.limits import check_clip_id, check_fps
from omnibench.clips.model import Clip, ClipInfo, ClipInput, FrameConditions, GroundTruthObject, Projection
from omnibench.clips.motion import with_motion_state
from omnibench.clips.sources import ImageListSource, VideoSource
from omnibench.errors import OmnibenchError


@dataclass(frozen=True)
class ReadOptions:
    """Facts about a clip that its annotation format does not carry.

    Parameters
    ----------
    clip_id : str, optional
        Clip name (default: the folder or file name); selects the video in a
        multi-video COCO file.
    frames : Path, optional
        Video file or image folder, overriding where the format says the frames are.
    frame_pattern : str, optional
        Glob or printf pattern of the frame images in an image folder.
    fps : float, optional
        Frame rate, overriding the one in the data (image sequences have none).
    projection : {"dual_fisheye", "equirect", "perspective"}, optional
        Geometry of the frames (default: what the format implies, else perspective).
    camera : mapping
        Camera block (``height_m``, lens calibration); empty when unknown.
    class_map : ClassMap, optional
        Dataset label -> canonical class (default: the format's own default map).
    exhaustive : bool, optional
        Whether every mover is annotated (default: True).
    min_object_area_px : int
        CDnet: smallest connected component of the motion label kept as an object.
    unlabelled_empty : bool
        YOLO / VOC: a frame without a label file has no objects (default: an error).
    duplicate_ids : {"error", "drop"}
        MOT, COCO, CVAT, DETRAC: a track id twice in one frame is refused (default), or its
        rows of that frame are taken out of scoring with a warning
        (:class:`~omnibench.clips.groundtruth.GroundTruthBuilder`).
    paths : PathRule
        Where the paths the clip's files name may lie (:mod:`omnibench.clips.formats.paths`); the default allows
        the dataset's own folder and the data root.
    without_frames : tuple of int, optional
        ``(width, height)`` of the annotated images: read the annotation without its frames (the frame count from
        the annotation, :class:`~omnibench.clips.sources.AnnotationOnlySource`; ``omnibench evaluate --size``).
        A size the annotation states must agree.
    """

    clip_id: str | None = None
    frames: Path | None = None
    frame_pattern: str | None = None
    fps: float | None = None
    projection: Projection | None = None
    camera: Mapping[str, Any] = field(default_factory=dict)
    class_map: ClassMap | None = None
    exhaustive: bool | None = None
    min_object_area_px: int = 25
    unlabelled_empty: bool = False
    duplicate_ids: DuplicateIds = "error"
    paths: PathRule = field(default_factory=PathRule)
    without_frames: tuple[int, int] | None = None


def frameless_size(options: ReadOptions, stated: tuple[int, int] | None, where: str) -> tuple[int, int]:
    """The image size of a clip read without frames: ``options.without_frames``, checked against the size the
    annotation states (``stated``, None when it states none).

    Raises
    ------
    OmnibenchError
        When the two differ.
    """
    if options.without_frames is None:
        raise ValueError("frameless_size needs options.without_frames")
    size = (int(options.without_frames[0]), int(options.without_frames[1]))
    if stated is not None and tuple(stated) != size:
        raise OmnibenchError(where, f"the annotation says the images are {stated[0]}x{stated[1]}, --size says "
                             f"{size[0]}x{size[1]}")
    return size


def assemble_clip(info: ClipInfo, source: VideoSource | ImageListSource, annotation: Path,
                  ground_truth: Mapping[int, tuple[GroundTruthObject, ...]], *,
                  label_mask=None, roi: np.ndarray | None = None,
                  frame_conditions: FrameConditions | None = None, warnings: tuple[str, ...] = (),
                  inputs: Iterable[ClipInput] = ()) -> Clip:
    """Check the frames against ``info`` and build the clip.

    Ground distances are filled when the camera is calibrated
    (:func:`~omnibench.clips.distances.with_ground_distances`), and the motion state of
    clips with track ids that do not carry one by the box rule
    (:func:`~omnibench.clips.motion.with_motion_state`). ``warnings`` are the reader's
    (:attr:`Clip.warnings`). The clip's :attr:`~omnibench.clips.model.Clip.inputs` are ``annotation``
    (when it is a file), the reader's further ``inputs`` (files it read besides the annotation and the
    frames), the frames of ``source`` and the label images of a :class:`~omnibench.clips.labels.LabelFolder`.

    Raises
    ------
    OmnibenchError
        When the clip id or the frame rate is outside its bounds (:mod:`omnibench.clips.limits`), or the frame
        count or frame size of ``source`` differs from ``info`` (the readers have already checked every annotated
        frame against ``info.num_frames``).
    """
    check_clip_id(info.clip_id, f"{annotation}: clip id")
    check_fps(float(info.fps), f"{annotation}: fps")
    if len(source) != info.num_frames:
        raise OmnibenchError(str(source.path), f"frame count mismatch: the frames hold {len(source)} frames, "
                             f"the annotation {annotation.name} says {info.num_frames}")
    if tuple(source.size) != tuple(info.frame_size):
        raise OmnibenchError(str(source.path), f"frame size {source.size[0]}x{source.size[1]} does not match the "
                             f"annotation's {info.frame_size[0]}x{info.frame_size[1]}")
    ground_truth = with_ground_distances(info, with_motion_state(info, ground_truth))
    files = [ClipInput("annotation", annotation)] if annotation.is_file() else []
    files += [*inputs, *source.inputs(), *(label_mask.inputs() if isinstance(label_mask, LabelFolder) else ())]
    return Clip(info=info, open_frames=source, ground_truth=ground_truth, label_mask=label_mask, roi=roi,
                frame_conditions=frame_conditions, warnings=tuple(warnings), inputs=unique_inputs(files))


def unique_inputs(inputs: Iterable[ClipInput]) -> tuple[ClipInput, ...]:
    """``inputs`` in order, each file once (its first role kept)."""
    seen: set[Path] = set()
    out = []
    for item in inputs:
        if item.path not in seen:
            seen.add(item.path)
            out.append(item)
    return tuple(out)


def relative_path(p: str | Path, base: Path) -> str:
    """``p`` relative to ``base`` when ``p`` is absolute (as given otherwise), POSIX separators."""
    p = Path(p)
    if not p.is_absolute():
        return p.as_posix()
    try:
        return Path(os.path.relpath(p, base.resolve() if not base.is_absolute() else base)).as_posix()
    except ValueError:  # another drive (Windows)
        return p.as_posix()
