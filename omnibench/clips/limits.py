"""The bounds of a clip's numbers and names, declared once for every reader and setting (``docs/config.md``, Bounds).

Every annotation reader, ``omnibench evaluate``'s prediction reader, the config and the command
line use these (the module imports nothing heavy, so the command line declares its options'
bounds with them), and a value is refused the same way wherever it comes from:

* a track id is an integer in ``0 ..`` :data:`MAX_TRACK_ID` (a signed 64-bit integer, the type of
  every id column), kept exact: ids are parsed from their text, never through a float (which
  holds integers exactly only up to ``2**53``);
* a frame number fits the 32-bit frame columns of the records (:data:`MAX_FRAME_INDEX`);
* a frame side is at most :data:`MAX_IMAGE_SIDE` pixels (``seqinfo.ini``, manifests);
* a box coordinate or size is at most :data:`MAX_BOX_PX` pixels in magnitude: far larger than
  any image, small enough that areas, centres and margins stay finite;
* a frame rate is finite, positive and at most :data:`MAX_CLIP_FPS`;
* a seed is an integer in ``0 ..`` :data:`MAX_SEED`, a frame count or warm-up at most :data:`MAX_CLIP_FRAMES`;
* a run has ``1 ..`` :data:`MAX_WORKERS` workers;
* a clip id is a non-empty line of printable text of at most :data:`MAX_CLIP_ID` characters
  (no NUL, newline or other control character: it is printed in reports and messages).
"""

from __future__ import annotations

import math
import unicodedata
from decimal import Decimal, InvalidOperation
from typing import TypeVar

from omnibench.errors import OmnibenchError

T = TypeVar("T")

#: Largest track id: the largest signed 64-bit integer (ids are ``int64`` in every table).
MAX_TRACK_ID = 2**63 - 1
#: Largest 0-based frame index: the largest signed 32-bit integer (frames are ``int32`` in the records).
MAX_FRAME_INDEX = 2**31 - 1
#: Largest magnitude of a box coordinate or size, pixels.
MAX_BOX_PX = 1_000_000.0
#: Longest side of a frame read from files, pixels.
MAX_IMAGE_SIDE = 65_536
#: Largest frame rate of a clip read from files (high-speed cameras included), frames per second.
MAX_CLIP_FPS = 10_000.0
#: Longest clip id, characters.
MAX_CLIP_ID = 200
#: Longest name of an annotation key read as the track id (COCO ``--id-key``, manifest ``id_key``), characters.
MAX_ID_KEY = 120
#: Most frames of a clip a config or evaluation setting may name (frames, warm-ups, chunks).
MAX_CLIP_FRAMES = 10_000_000
#: Most worker processes of a run (config ``executor.workers`` and ``--workers``; a C int would overflow far past it).
MAX_WORKERS = 1024
#: Largest seed (of a synthetic clip, a sweep's sample, the bootstrap): 32 bits, which every seeded generator
#: takes whole (the bootstrap keeps only the low 32 bits of its seed, so larger seeds would alias smaller ones).
MAX_SEED = 2**32 - 1


def parse_integer(text: str, where: str, name: str) -> int:
    """The exact integer a text field holds (``12``, ``12.0``, ``1.2e1``), never rounded through a float.

    Raises
    ------
    OmnibenchError
        At ``where`` when the text is not a number, not an integer, or beyond 64 bits.
    """
    try:
        value = Decimal(text)
    except InvalidOperation:
        raise OmnibenchError(where, f"malformed line: {name} {text!r} is not a number") from None
    if not value.is_finite() or value != value.to_integral_value():
        raise OmnibenchError(where, f"malformed line: {name} {text!r} is not an integer")
    if value.adjusted() > 19:  # more than 20 digits: past 64 bits, and int() would build the whole number
        raise OmnibenchError(where, f"{name} {text} is outside the 64-bit integer range")
    return int(value)


def track_id_problem(track_id: int) -> str | None:
    """What is wrong with a track id (None when it lies in ``0 .. MAX_TRACK_ID``)."""
    if track_id < 0:
        return f"track id {track_id} is negative (ids are 0 .. 2**63-1; MOTChallenge's -1 means no identity)"
    if track_id > MAX_TRACK_ID:
        return f"track id {track_id} is past the 64-bit range (ids are 0 .. 2**63-1)"
    return None


def _checked(value: T, problem: str | None, where: str) -> T:
    """``value`` when ``problem`` is None, else the one-line error at ``where``."""
    if problem:
        raise OmnibenchError(where, problem)
    return value


def check_track_id(track_id: int, where: str) -> int:
    """``track_id`` when it is a valid id, else the one-line error at ``where``."""
    return _checked(track_id, track_id_problem(track_id), where)


def box_too_large(values: tuple[float, ...]) -> bool:
    """Whether a coordinate or size of a box exceeds :data:`MAX_BOX_PX` in magnitude."""
    return any(abs(v) > MAX_BOX_PX for v in values)


def fps_problem(fps: float) -> str | None:
    """What is wrong with a frame rate (None when it is finite, positive and at most :data:`MAX_CLIP_FPS`)."""
    if not math.isfinite(fps) or not 0 < fps <= MAX_CLIP_FPS:
        return f"frame rate {fps!r} must be a number in (0, {MAX_CLIP_FPS:g}] frames per second"
    return None


def check_fps(fps: float, where: str) -> float:
    """``fps`` when it is a valid frame rate, else the one-line error at ``where``."""
    return _checked(fps, fps_problem(fps), where)


def clip_id_problem(clip_id: str) -> str | None:
    """What is wrong with a clip id (None when it is printable text of 1 .. :data:`MAX_CLIP_ID` characters)."""
    if not clip_id:
        return "a clip id must not be empty"
    if len(clip_id) > MAX_CLIP_ID:
        return f"clip id of {len(clip_id)} characters is longer than {MAX_CLIP_ID}"
    bad = next((c for c in clip_id if unicodedata.category(c) in ("Cc", "Cs", "Zl", "Zp")), None)
    if bad is not None:
        return f"clip id {clip_id!r} holds the control character {bad!r} (NUL, newline ... are not allowed)"
    return None


def check_clip_id(clip_id: str, where: str) -> str:
    """``clip_id`` when it is a valid clip id, else the one-line error at ``where``."""
    return _checked(clip_id, clip_id_problem(clip_id), where)
