"""Image and video paths handed to OpenCV, safely.

OpenCV takes file names as C strings: a path whose name is not valid UTF-8 (Python keeps the raw bytes
as surrogate escapes) crashes it with a segmentation fault instead of an error. Images are therefore read
from their bytes (``np.fromfile`` + ``cv2.imdecode``, which never sees the name), and a path that OpenCV
must open itself (a video) is checked first and refused in one line.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from omnibench.errors import OmnibenchError


def opencv_path(path: str | Path, what: str) -> str:
    """The path as a string OpenCV can open, or a one-line error when its name is not valid UTF-8.

    Raises
    ------
    OmnibenchError
        At the path (shown with escapes) when it cannot be encoded.
    """
    text = os.fspath(path)
    if printable(text) != text:
        raise OmnibenchError(printable(text), f"{what} path is not valid UTF-8 (rename the file or folder)")
    return text


def printable(text: str) -> str:
    """``text`` as it can be printed: bytes of a name that is not valid UTF-8 shown as ``\\xNN``."""
    return os.fsencode(text).decode("utf-8", errors="backslashreplace")


def read_image(path: str | Path, flags: int, where: str, what: str) -> np.ndarray:
    """Decode an image file from its bytes (any file name), raising at ``where`` when missing or unreadable.

    Parameters
    ----------
    path : str or Path
        The image file.
    flags : int
        ``cv2.IMREAD_COLOR`` or ``cv2.IMREAD_GRAYSCALE``.
    where, what : str
        The error's place and the kind of file, for the messages.
    """
    if not os.path.isfile(path):
        raise OmnibenchError(where, f"{what} not found")
    data = np.fromfile(path, dtype=np.uint8)
    import cv2  # imported where used: OpenCV costs a fraction of a second to load

    image = cv2.imdecode(data, flags) if data.size else None
    if image is None:
        raise OmnibenchError(where, f"cannot read {what} (corrupt or not an image)")
    return image
