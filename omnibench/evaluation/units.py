"""The independent units behind the intervals of rates: objects, or blocks of frames.

A rate's interval resamples units that are independent of each other within a clip, and,
with enough clips, the clips they belong to (:mod:`omnibench.evaluation.intervals`). Where the ground truth carries real track ids
(``ClipInfo.has_track_ids``: synthetic clips, MOTChallenge, UA-DETRAC, CVAT tracks, COCO with
track ids) the unit is the *object*: the frames of one object are correlated. Where it does
not (COCO without track ids, YOLO, VOC, CDnet), every box is its own "object"; resampling
those boxes treats the objects of one frame and of consecutive frames as independent and
gives intervals far too narrow (+/- 0.7 points on 177 frames of a real clip). There the unit is
a *block of consecutive scored frames* instead, and object-level rates are not reported.

RECON (the choice of unit is not in [P]): non-overlapping blocks of
:data:`BLOCK_SECONDS` of frames, counted from the first scored frame (Carlstein's
non-overlapping block bootstrap). A block keeps the correlation between the boxes of one
frame (one lighting change or gust affects them all) and between consecutive frames (an object
missed in one frame is likely missed in the next), which single frames would not; one second
is the shortest time in which the scene's objects move on by more than their own size at
intersection speeds, and keeps enough blocks for an interval on clips of a few seconds (a
177-frame clip at 30 fps has 6 blocks; :data:`~omnibench.evaluation.intervals.MIN_UNITS` is 5).
Correlation longer than a block (an object hidden for several seconds) is not captured.

The false-positive rate has no objects at all (a false positive lies on none): its units are
the same blocks of scored frames on every clip (:func:`frame_blocks`), since one gust of
wind or one light change gives false positives in several consecutive frames.
"""

from __future__ import annotations

import numpy as np

from omnibench.clips.model import ClipInfo

#: Length of a block of frames, seconds (RECON, module docstring).
BLOCK_SECONDS = 1.0
#: Kind of a unit: an annotated object, or a block of frames of a clip without track ids.
OBJECT = "object"
FRAMES = "frames"


def frames_per_block(fps: float) -> int:
    """Frames in a block of :data:`BLOCK_SECONDS` at ``fps`` (at least 1; 1 when the rate is unknown)."""
    return max(1, int(round(BLOCK_SECONDS * fps))) if fps > 0 else 1


def block_frames(info: ClipInfo) -> int | None:
    """Frames per block of a clip without track ids (at least 1); None when its ids are real (units are objects)."""
    if info.has_track_ids:
        return None
    return frames_per_block(info.fps)


def frame_blocks(counts: np.ndarray, block: int) -> np.ndarray:
    """Per-frame counts summed over non-overlapping blocks of ``block`` frames, counted from the first.

    Parameters
    ----------
    counts : ndarray
        One count per scored frame, in order.
    block : int
        Frames per block (:func:`frames_per_block`); the last block may be shorter.

    Returns
    -------
    ndarray
        One sum per block (int64).
    """
    counts = np.asarray(counts, dtype=np.int64)
    if len(counts) == 0:
        return np.zeros(0, dtype=np.int64)
    return np.add.reduceat(counts, np.arange(0, len(counts), max(1, int(block)))).astype(np.int64)


def unit_keys(frame: np.ndarray, obj: np.ndarray, prefix: str, block: int | None,
              first_frame: int) -> tuple[np.ndarray, str]:
    """The unit key of every ground-truth instance, and the kind of unit.

    Parameters
    ----------
    frame, obj : ndarray
        Frame index and object key (``ground_truth_table``'s ``object``) of each instance.
    prefix : str
        Makes keys unique across clips (the clip id).
    block : int or None
        Frames per block (:func:`block_frames`); None: the unit is the object.
    first_frame : int
        First scored frame; blocks are counted from it.

    Returns
    -------
    tuple
        Keys (``<prefix>/<object>`` or ``<prefix>/frames <first>-<last>``) and :data:`OBJECT` or :data:`FRAMES`.
    """
    if block is None:
        return prefix + "/" + np.asarray(obj).astype(str).astype(object), OBJECT
    start = first_frame + (np.asarray(frame, dtype=np.int64) - first_frame) // block * block
    keys = [f"{prefix}/frames {s:06d}-{s + block - 1:06d}" for s in start.tolist()]
    return np.asarray(keys, dtype=object), FRAMES
