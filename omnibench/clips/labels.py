"""Lazily read per-frame label masks (CDnet codes) and ROI images.

CDnet label images code each pixel as 0 static, 50 hard shadow, 85 outside the ROI,
170 unknown motion, 255 motion (``docs/formats.md``). :class:`LabelFolder`
reads one frame's mask on demand, so a long clip never holds its masks in memory.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from omnibench.clips.imagefiles import read_image
from omnibench.clips.model import ClipInput
from omnibench.errors import OmnibenchError

LABEL_CODES: tuple[int, ...] = (0, 50, 85, 170, 255)
#: 255 at every byte value that is not a CDnet code (a lookup table: one pass over a mask finds them).
_INVALID_CODE = np.full(256, 255, dtype=np.uint8)
_INVALID_CODE[list(LABEL_CODES)] = 0


class LabelFolder:
    """Callable ``label_mask(i)`` over a folder of label PNGs.

    Parameters
    ----------
    folder : Path
        The folder.
    size : tuple of int
        Expected ``(width, height)`` (the clip's reference size).
    num_frames : int
        Frames of the clip.
    pattern : str
        printf pattern of the file name of a frame number (``%06d.png``).
    first_number : int
        File number of frame 0 (0 for native labels, 1 for CDnet ``gt000001.png``).
    """

    def __init__(self, folder: Path, size: tuple[int, int], num_frames: int,
                 pattern: str = "%06d.png", first_number: int = 0) -> None:
        if not folder.is_dir():
            raise OmnibenchError(str(folder), "label folder not found")
        self.folder = folder
        self.size = size
        self.num_frames = num_frames
        self.pattern = pattern
        self.first_number = first_number

    def path_of(self, index: int) -> Path:
        """The label file of 0-based frame ``index``."""
        return self.folder / (self.pattern % (index + self.first_number))

    def inputs(self) -> tuple[ClipInput, ...]:
        """The label image of every frame, in frame order (:attr:`omnibench.clips.model.Clip.inputs`)."""
        return tuple(ClipInput("label image", self.path_of(i)) for i in range(self.num_frames))

    def __call__(self, index: int) -> np.ndarray:
        """The ``uint8`` label mask of frame ``index``.

        Raises
        ------
        OmnibenchError
            ``<file> frame N`` when the file is missing or unreadable, has the wrong
            size, or holds a value that is not a CDnet code.
        """
        if not 0 <= index < self.num_frames:
            raise OmnibenchError(f"{self.folder} frame {index + 1}", f"no such frame (clip has {self.num_frames})")
        path = os.path.join(self.folder, self.pattern % (index + self.first_number))  # no Path: pathlib interns names
        where = f"{path} frame {index + 1}"
        mask = read_gray(path, where, "label mask")
        check_size(mask, self.size, where, "label mask")
        if has_invalid_code(mask):
            bad = sorted(set(np.unique(mask).tolist()) - set(LABEL_CODES))
            raise OmnibenchError(where, f"label mask has values {bad[:5]} that are not CDnet codes {LABEL_CODES}")
        return mask


def has_invalid_code(mask: np.ndarray) -> bool:
    """True if a ``uint8`` label mask holds a value that is not one of :data:`LABEL_CODES`."""
    import cv2

    return bool(cv2.countNonZero(cv2.LUT(np.ascontiguousarray(mask), _INVALID_CODE)))


def read_gray(path: str | Path, where: str, what: str) -> np.ndarray:
    """Read an image as single-channel ``uint8`` (raise at ``where`` when missing or unreadable)."""
    import cv2  # imported where used: reading annotations without label images does not load OpenCV

    return read_image(path, cv2.IMREAD_GRAYSCALE, where, f"{what} file")


def check_size(img: np.ndarray, size: tuple[int, int], where: str, what: str) -> None:
    """Raise at ``where`` unless ``img`` is ``size = (width, height)``."""
    if (img.shape[1], img.shape[0]) != tuple(size):
        raise OmnibenchError(where, f"{what} is {img.shape[1]}x{img.shape[0]}, expected {size[0]}x{size[1]}")
