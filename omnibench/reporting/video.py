"""Video files of overlays: the containers and codecs ``omnibench render`` writes.

The OpenCV wheel omnibench installs (``opencv-contrib-python-headless``) encodes through
its own FFmpeg build, which has no H.264 encoder. It does encode VP8 in WebM, which every
Chromium- and Firefox-based browser plays in a ``<video>`` element, so ``.webm`` is the
default; ``.mp4`` (MPEG-4 part 2, ``mp4v``) is kept for desktop players and tools that
want it, and browsers do not play it. VP9 is encoded too, but at about one second per
1280 x 640 frame on one core, too slow for a clip.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2

from omnibench.errors import OmnibenchError


@dataclass(frozen=True)
class VideoFormat:
    """A container and the codec written into it.

    Parameters
    ----------
    suffix : str
        File extension, with the dot.
    fourcc : str
        OpenCV's four-character code of the codec.
    browsers : bool
        True when browsers play the file in a ``<video>`` element.
    """

    suffix: str
    fourcc: str
    browsers: bool


#: The formats ``render`` writes, by file extension (the first is the default).
FORMATS = {".webm": VideoFormat(".webm", "VP80", True), ".mp4": VideoFormat(".mp4", "mp4v", False)}
#: The extension the report's ``render`` command line names.
DEFAULT_SUFFIX = ".webm"


def format_of(path: Path) -> VideoFormat:
    """The format of an output file, by its extension.

    Raises
    ------
    OmnibenchError
        An extension of no format in :data:`FORMATS`.
    """
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise OmnibenchError(str(path), "the overlay video must be a .webm file (VP8, plays in browsers) or an "
                                        ".mp4 file (mp4v, for desktop players)")
    return fmt


def open_writer(path: Path, fmt: VideoFormat, fps: float, size: tuple[int, int], where: str) -> cv2.VideoWriter:
    """An opened OpenCV writer of ``fmt`` at ``path`` (whose extension picks the container).

    FFmpeg's remark that WebM keeps no codec tag is written straight to the process's standard
    error by the library; it is held back here, since the file written is the one asked for.

    Raises
    ------
    OmnibenchError
        The installed OpenCV cannot open such a writer (named at ``where``).
    """
    with _quiet_stderr():
        writer = cv2.VideoWriter(str(path), cv2.VideoWriter.fourcc(*fmt.fourcc), fps, size)
    if not writer.isOpened():
        writer.release()
        raise OmnibenchError(where, f"OpenCV cannot open a {fmt.fourcc} video writer here")
    return writer


@contextlib.contextmanager
def _quiet_stderr() -> Iterator[None]:
    """Send file descriptor 2 to the null device for the duration (native libraries print there)."""
    fd = 2
    try:
        sys.stderr.flush()
        saved = os.dup(fd)
    except (OSError, ValueError):  # no standard error to protect
        yield
        return
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), fd)
        yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)
