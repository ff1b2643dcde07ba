"""The clip model: what every frame source and annotation format turns into.

A :class:`Clip` is a stream of frames plus its ground truth. Frame indices are
0-based everywhere inside omnibench (formats convert from their own numbering).
Ground-truth boxes are in the clip's *reference frame* (:attr:`ClipInfo.reference_size`):
the frame itself for ``equirect`` and ``perspective`` clips, and the ERP image the
clip's annotations were made in for ``dual_fisheye`` clips. Evaluation rescales them to
whatever resolution a detector worked at (see ``DetectorOutput.image_size``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from omnibench.camera.seam import Box
from omnibench.clips.choices import Projection

CANONICAL_CLASSES: tuple[str, ...] = ("vehicle", "pedestrian", "cyclist", "wheelchair", "other")
IgnoreRule = Literal["region", "match", "none"]
IGNORE_RULES: tuple[str, ...] = ("region", "match", "none")
InputRole = Literal["manifest", "annotation", "video", "frame image", "frame store", "label image", "ROI image"]


@dataclass(frozen=True, slots=True)
class GroundTruthObject:
    """One annotated object in one frame.

    Parameters
    ----------
    track_id : int or None
        Identity across frames; None when the dataset has no identities (CDnet).
    cls : str
        Canonical class, one of :data:`CANONICAL_CLASSES`.
    box : Box
        Box of the visible part in the reference frame, periodic-x convention for ERP.
    distance_m : float or None
        Ground distance from the camera foot to the object's ground contact, metres;
        None when unknown (never invented).
    ground_xy : tuple of float or None
        Ground-plane position ``(X, Z)`` in metres, camera foot at the origin.
    visibility : float
        Visible fraction in ``[0, 1]``.
    group_id : int or None
        Walking group ([P] Sec. V-A: a group may be detected as one object).
    ignore : bool
        Not scored: the object never counts as missed; what it does to predictions is ``ignore_rule``.
    subclass : str or None
        Finer label (``car``, ``bus``, ``stroller`` ...).
    full_box : Box or None
        Box of the whole object including occluded parts, when known.
    ground_velocity : tuple of float or None
        Ground-plane velocity ``(VX, VZ)`` in m/s on the axes of ``ground_xy``, when known
        (synthetic scenes).
    moving : bool or None
        Whether the object moves in this frame (:mod:`omnibench.clips.motion`: ground speed
        above :data:`~omnibench.clips.motion.MOVING_SPEED_MPS` in synthetic scenes, box motion
        for real clips with track ids); None when unknown (clips without identities).
    waiting_s : float or None
        Seconds the object has stood still so far (0 while it moves); None when unknown.
    angle_deg : float
        Rotation of ``box`` about its centre, degrees clockwise on the image (rotated boxes of
        fisheye sets, ``[cx, cy, w, h, angle]``); 0 for an axis-aligned box. Matching uses the
        rotated box; distances, motion and overlays use ``box`` (RECON).
    ignore_rule : {"region", "match", "none"}
        For an ignored object, the predictions it removes from scoring (neither true nor false
        positives): ``region`` the one matched to it and every unmatched one whose centre lies in
        its box (an ignore region: DETRAC, COCO crowds); ``match`` only the one matched to it
        (MOTChallenge distractors, as TrackEval); ``none`` none (MOTChallenge flag-0 rows of other
        classes: a prediction on it stays a false positive, as TrackEval). Unused when not ignored.
    """

    track_id: int | None
    cls: str
    box: Box
    distance_m: float | None = None
    ground_xy: tuple[float, float] | None = None
    visibility: float = 1.0
    group_id: int | None = None
    ignore: bool = False
    subclass: str | None = None
    full_box: Box | None = None
    ground_velocity: tuple[float, float] | None = None
    moving: bool | None = None
    waiting_s: float | None = None
    ignore_rule: IgnoreRule = "region"
    angle_deg: float = 0.0


@dataclass(frozen=True)
class FrameConditions:
    """Per-frame scene conditions of a clip (the renderer's lighting record, ``docs/metrics.md``).

    [P] Sec. III-A argues that the GMM background model is robust to light that "sometimes
    changes sharply following the changes of cloud conditions"; this record marks the frames
    where that happens so that metrics can be split into steady and lighting-event frames.

    Parameters
    ----------
    light_change : ndarray of float
        One value per frame: mean over the ground of the relative change of its
        illumination over the last ``window_frames`` frames (``|L_k / L_{k-n} - 1|``; the
        window is clipped at frame 0). Definition in :mod:`omnibench.clips.synth.lightmeter`.
    lighting_event : ndarray of bool
        One value per frame: ``light_change > threshold``.
    window_frames : int
        The window ``n`` in frames.
    threshold : float
        The relative change above which a frame is inside a lighting event.
    """

    light_change: np.ndarray
    lighting_event: np.ndarray
    window_frames: int
    threshold: float

    def __post_init__(self) -> None:
        if self.light_change.shape != self.lighting_event.shape or self.light_change.ndim != 1:
            raise ValueError("light_change and lighting_event must be 1-D arrays of one value per frame")

    def __len__(self) -> int:
        return int(self.light_change.size)


@dataclass(frozen=True, slots=True)
class ClipInfo:
    """Everything about a clip except its pixels and its annotations.

    Parameters
    ----------
    clip_id : str
        Unique name of the clip within a run.
    fps : float
        Frames per second.
    frame_size : tuple of int
        ``(width, height)`` of the source frames.
    num_frames : int
        Number of frames.
    projection : {"dual_fisheye", "equirect", "perspective"}
        Geometry of the source frames.
    camera : mapping
        Camera data block (height in metres, lens calibration, perspective calibration),
        interpreted by :mod:`omnibench.camera`; empty when unknown.
    reference_size : tuple of int
        ``(width, height)`` of the frame the ground-truth boxes refer to.
    evaluated_frames : tuple of int
        Half-open ``[start, stop)`` range of scored frames (CDnet temporal ROI).
    exhaustive : bool
        True if every mover is annotated; false-positive metrics are computed only then.
    has_track_ids : bool
        True if ground truth carries identities (tracking metrics need them).
    source : str
        Where the clip came from (path or generator spec), for messages and manifests.
    """

    clip_id: str
    fps: float
    frame_size: tuple[int, int]
    num_frames: int
    projection: Projection
    camera: Mapping[str, Any] = field(default_factory=dict)
    reference_size: tuple[int, int] | None = None
    evaluated_frames: tuple[int, int] | None = None
    exhaustive: bool = True
    has_track_ids: bool = True
    source: str = ""

    @property
    def periodic(self) -> bool:
        """True when frames (after ERP conversion) wrap around in x."""
        return self.projection in ("dual_fisheye", "equirect")

    @property
    def ref_size(self) -> tuple[int, int]:
        """Reference size, defaulting to the frame size."""
        return self.reference_size or self.frame_size

    @property
    def scored_range(self) -> tuple[int, int]:
        """The evaluated range, defaulting to all frames."""
        return self.evaluated_frames or (0, self.num_frames)


@dataclass(frozen=True, slots=True)
class ClipInput:
    """One file a clip is read from.

    Parameters
    ----------
    role : {"manifest", "annotation", "video", "frame image", "frame store", "label image", "ROI image"}
        What the file holds (``annotation`` covers every file of the ground truth and its metadata: a
        MOTChallenge ``gt.txt`` and ``seqinfo.ini``, a native file and its Parquet sidecar, YOLO label files ...).
    path : Path
        The file, as the reader opened it.
    """

    role: InputRole
    path: Path


@dataclass
class Clip:
    """A clip: its info, a frame stream, and its ground truth.

    Parameters
    ----------
    info : ClipInfo
        Static description.
    open_frames : callable
        Returns a fresh iterator of BGR ``uint8`` frames, one at a time (memory does
        not depend on clip length). Each call starts from frame 0.
    ground_truth : mapping of int to tuple of GroundTruthObject
        Objects per 0-based frame index; frames without objects may be absent.
    label_mask : callable or None
        ``label_mask(i)`` returns the CDnet-coded label image of frame ``i``
        (0, 50, 85, 170, 255) in the reference frame, or None when there is none.
    roi : ndarray or None
        Region-of-interest mask (non-zero = evaluated) in the reference frame.
    frame_conditions : FrameConditions or None
        Per-frame lighting record (synthetic clips); None when the clip does not carry one
        (real clips).
    warnings : tuple of str
        What the reader changed in or doubted about the annotation, one line each
        (e.g. rows dropped by ``duplicate_ids: drop``); ``clips inspect``, ``evaluate`` and
        ``run`` print them and a run's notes keep them (``docs/metrics.md``).
    inputs : tuple of ClipInput
        Every file the clip is read from (manifest, annotation files, frames, label and ROI images), each once;
        the runner fingerprints them into the identity of the clip's jobs (``docs/guarantees.md``, "A changed
        input is noticed").
    """

    info: ClipInfo
    open_frames: Callable[[], Iterator[np.ndarray]]
    ground_truth: Mapping[int, tuple[GroundTruthObject, ...]] = field(default_factory=dict)
    label_mask: Callable[[int], np.ndarray | None] | None = None
    roi: np.ndarray | None = None
    frame_conditions: FrameConditions | None = None
    warnings: tuple[str, ...] = ()
    inputs: tuple[ClipInput, ...] = ()

    def frames(self) -> Iterator[np.ndarray]:
        """Iterate over the frames from the first."""
        return self.open_frames()

    def objects(self, frame_index: int) -> tuple[GroundTruthObject, ...]:
        """Ground-truth objects of one frame (empty tuple when none)."""
        return tuple(self.ground_truth.get(frame_index, ()))
