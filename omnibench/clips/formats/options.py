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
from omnibench.clips.sources import CONSECUTIVE, FrameNumbering, FrameSource, ImageListSource, VideoSource
from omnibench.errors import OmnibenchError

#: The frame rate assumed for image frames when nothing gives one (a manifest or a file opened directly).
DEFAULT_IMAGE_FPS = 30.0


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
    frame_range : tuple of int, optional
        The frames to score, 0-based half-open ``[start, stop)`` (manifest ``frame_range``, 1-based inclusive):
        annotation rows outside it are not read (a UA-DETRAC file longer than its frames), and the clip's
        evaluated range is cut to it.
    numbering : FrameNumbering
        How an image folder is numbered: consecutive (default), or a sampled set whose frame numbers are the
        numbers in the file names (manifest ``frame_numbers``, ``frame_step``).
    id_key : str, optional
        COCO: the annotation key that holds the track id (default ``track_id``, else ``instance_id``).
    default_fps : float or None
        The frame rate of image frames when neither ``fps`` nor the files give one (30); None refuses such a
        clip, naming ``--fps`` (``omnibench clips add``: the rate judges the real-time claim, so it is never
        assumed there).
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
    frame_range: tuple[int, int] | None = None
    numbering: FrameNumbering = CONSECUTIVE
    id_key: str | None = None
    default_fps: float | None = DEFAULT_IMAGE_FPS

    def frame_rate(self, recorded: float | None, where: str) -> float:
        """``fps``, else the rate the files record, else :attr:`default_fps`.

        Raises
        ------
        OmnibenchError
            At ``where`` when none is known and :attr:`default_fps` is None.
        """
        rate = self.fps or recorded or self.default_fps
        if not rate:
            raise OmnibenchError(where, "the frames are images, which carry no frame rate, and the annotation "
                                 "records none; give --fps (or fps: in the manifest)")
        return float(rate)

    def kept(self, frame: int) -> bool:
        """Whether an annotation row of 0-based ``frame`` is read (inside :attr:`frame_range`, or no range given)."""
        return self.frame_range is None or self.frame_range[0] <= frame < self.frame_range[1]


def frame_of(source: FrameSource, number: int) -> int | None:
    """The 0-based frame of the annotation's 1-based frame ``number``: ``number - 1``, or the image whose file
    number it is in a sampled image set (None when no image has it)."""
    return source.frame_of(number) if isinstance(source, ImageListSource) else number - 1


def dropped_rows_warning(where: str, rows: int, first: int | None) -> tuple[str, ...]:
    """The warning of annotation rows whose frame number no image of a sampled set has (none when ``rows`` is 0)."""
    if not rows:
        return ()
    return (f"{where}: {rows} annotation row{'' if rows == 1 else 's'} of frames without an image were not read "
            f"(frame numbers from the file names; first: frame {first})",)


def scored_range(evaluated: tuple[int, int] | None, frame_range: tuple[int, int] | None, num_frames: int,
                 where: str) -> tuple[int, int] | None:
    """The evaluated range of a clip cut to ``frame_range`` (both 0-based half-open).

    Raises
    ------
    OmnibenchError
        At ``where`` when ``frame_range`` ends past the frames or shares no frame with the evaluated range.
    """
    if frame_range is None:
        return evaluated
    start, stop = frame_range
    if stop > num_frames:
        raise OmnibenchError(where, f"frame range {start + 1}-{stop} ends past the {num_frames} frames present")
    if evaluated is not None:
        start, stop = max(start, evaluated[0]), min(stop, evaluated[1])
        if start >= stop:
            raise OmnibenchError(where, f"frame range {frame_range[0] + 1}-{frame_range[1]} shares no frame with "
                                 f"the annotation's evaluated frames {evaluated[0] + 1}-{evaluated[1]}")
    return (start, stop) if (start, stop) != (0, num_frames) else None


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
    check_frames(info, source, annotation)
    ground_truth = with_ground_distances(info, with_motion_state(info, ground_truth))
    files = [ClipInput("annotation", annotation)] if annotation.is_file() else []
    files += [*inputs, *source.inputs(), *(label_mask.inputs() if isinstance(label_mask, LabelFolder) else ())]
    return Clip(info=info, open_frames=source, ground_truth=ground_truth, label_mask=label_mask, roi=roi,
                frame_conditions=frame_conditions, warnings=tuple(warnings), inputs=unique_inputs(files))


def check_frames(info: ClipInfo, source: FrameSource, annotation: Path) -> None:
    """The checks of :func:`assemble_clip` on the clip id, the frame rate and the frames of ``source``.

    Raises
    ------
    OmnibenchError
        As :func:`assemble_clip`.
    """
    check_clip_id(info.clip_id, f"{annotation}: clip id")
    check_fps(float(info.fps), f"{annotation}: fps")
    where = str(getattr(source, "path", annotation))
    if len(source) != info.num_frames:
        raise OmnibenchError(where, f"frame count mismatch: the frames hold {len(source)} frames, "
                             f"the annotation {annotation.name} says {info.num_frames}")
    if tuple(source.size) != tuple(info.frame_size):
        raise OmnibenchError(where, f"frame size {source.size[0]}x{source.size[1]} does not match the "
                             f"annotation's {info.frame_size[0]}x{info.frame_size[1]}")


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
