"""Frame sources: video files, image folders, raw frame arrays and packed frame stores, streamed one frame at a time.

Both sources know their length, frame rate and frame size before any frame is decoded,
and every iteration starts a fresh decoder at frame 0, so memory does not depend on the
clip's length (``docs/formats.md``, "Frame sources"). A file that cannot be opened, an empty video,
a video that ends early (truncated or corrupt), a gap in an image sequence or an image of
the wrong size raises :class:`~omnibench.errors.OmnibenchError` naming the file and the
frame, counted from 1 as ``clips inspect`` shows frames.

An image folder is numbered by the last number in each file name. By default the numbers must be
consecutive; a sampled set (``frame1000.jpg``, ``frame1010.jpg``, ...) is read with a
:class:`FrameNumbering` that takes the frame numbers from the names, optionally checking their step
(``docs/formats.md``, "Frame ranges and sampled frames").
"""

from __future__ import annotations

import fnmatch
import re
from collections.abc import Collection, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from omnibench.clips.imagefiles import opencv_path, printable, read_image
from omnibench.clips.model import ClipInput
from omnibench.clips.packed.layout import STORE_SUFFIX
from omnibench.errors import OmnibenchError

if TYPE_CHECKING:
    import cv2

VIDEO_SUFFIXES: tuple[str, ...] = (".mp4", ".avi", ".mkv", ".mov", ".m4v", ".webm", ".mpg", ".mpeg")
ARRAY_SUFFIX = ".npy"
IMAGE_SUFFIXES: tuple[str, ...] = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".pgm")
_NUMBER = re.compile(r"(\d+)")


@dataclass(frozen=True)
class FrameNumbering:
    """How the images of a folder are numbered (manifest ``frame_numbers`` and ``frame_step``).

    Parameters
    ----------
    from_names : bool
        The frame numbers of the annotation are the numbers in the image file names (a sampled set:
        ``frame1000.jpg`` is annotation frame 1000); False: the images are frames 1, 2, ... in order.
    step : int or None
        The spacing the file numbers must keep (a gap names the missing file); None = any increasing
        numbers (only with ``from_names``).
    """

    from_names: bool = False
    step: int | None = 1

    @property
    def sampled(self) -> bool:
        """Whether the frame numbers come from the names (not consecutive positions)."""
        return self.from_names or self.step != 1


CONSECUTIVE = FrameNumbering()
"""The default numbering: consecutive file numbers, frames 1, 2, ... in order."""


class FrameSource:
    """What every frame source shares: its length, frame rate and frame size known before
    decoding, and a call that starts a fresh iterator (so a source is a ``Clip.open_frames``).

    Subclasses set ``_count``, ``_fps`` and ``_size`` and implement ``__iter__``.
    """

    _count: int
    _fps: float
    _size: tuple[int, int]

    def __len__(self) -> int:
        return self._count

    def __call__(self) -> Iterator[np.ndarray]:
        """A fresh frame iterator from frame 0."""
        return iter(self)

    def __iter__(self) -> Iterator[np.ndarray]:
        raise NotImplementedError

    def inputs(self) -> tuple[ClipInput, ...]:
        """The files the frames are read from (:attr:`omnibench.clips.model.Clip.inputs`)."""
        raise NotImplementedError

    @property
    def fps(self) -> float:
        """Frame rate (0.0 when unknown)."""
        return self._fps

    @property
    def size(self) -> tuple[int, int]:
        """``(width, height)`` of the frames."""
        return self._size


class VideoSource(FrameSource):
    """A video file decoded through OpenCV (mp4, avi, mkv ...).

    Parameters
    ----------
    path : str or Path
        The video file.

    Raises
    ------
    OmnibenchError
        When the file is missing, cannot be opened, or holds no frames.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise OmnibenchError(str(self.path), "video file not found")
        cap = self._open()
        try:
            import cv2  # imported where used: reading annotations without frames does not load OpenCV

            self._count = int(round(cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0))
            self._fps = float(cap.get(cv2.CAP_PROP_FPS) or 0.0)
            self._size = (int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)), int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT)))
        finally:
            cap.release()
        if self._count <= 0 or self._size[0] <= 0 or self._size[1] <= 0:
            raise OmnibenchError(str(self.path), "empty video: no frames")

    def inputs(self) -> tuple[ClipInput, ...]:
        """The video file."""
        return (ClipInput("video", self.path),)

    def _open(self) -> cv2.VideoCapture:
        import cv2

        cap = cv2.VideoCapture(opencv_path(self.path, "video"))
        if not cap.isOpened():
            cap.release()
            raise OmnibenchError(str(self.path), "cannot open video (empty, truncated or corrupt file, or unsupported codec)")
        return cap

    def __iter__(self) -> Iterator[np.ndarray]:
        """Yield BGR ``uint8`` frames from frame 0.

        Raises
        ------
        OmnibenchError
            ``<file> frame N`` (1-based) when frame ``N`` cannot be decoded before the container's
            frame count is reached (truncated or corrupt video), or has the wrong size.
        """
        cap = self._open()
        try:
            for i in range(self._count):
                ok, frame = cap.read()
                if not ok or frame is None:
                    raise OmnibenchError(f"{self.path} frame {i + 1}",
                                         f"cannot decode frame {i + 1} of {self._count} (truncated or corrupt video)")
                if (frame.shape[1], frame.shape[0]) != self._size:
                    raise OmnibenchError(f"{self.path} frame {i + 1}",
                                         f"frame is {frame.shape[1]}x{frame.shape[0]}, expected "
                                         f"{self._size[0]}x{self._size[1]}")
                yield frame
        finally:
            cap.release()


class ImageListSource(FrameSource):
    """An explicit list of image files, one per frame, in frame order.

    Parameters
    ----------
    files : sequence of Path
        The frame images.
    fps : float, optional
        Frame rate (images carry none); 0.0 when unknown.
    where : str
        What to name when the list is empty.
    numbers : sequence of int, optional
        The annotation's frame number of each image, when they are not 1, 2, ... (a sampled set whose numbers
        come from the file names); :meth:`frame_of` looks them up.

    Raises
    ------
    OmnibenchError
        When the list is empty or the first image cannot be read.
    """

    def __init__(self, files: Sequence[Path], fps: float | None = None, where: str = "image list",
                 numbers: Sequence[int] | None = None) -> None:
        if not files:
            raise OmnibenchError(where, "no frame images")
        self.files = [Path(f) for f in files]
        self.path = Path(where)
        self.numbers: tuple[int, ...] | None = tuple(numbers) if numbers is not None else None
        self._index = {n: i for i, n in enumerate(self.numbers)} if self.numbers is not None else None
        self._fps = float(fps or 0.0)
        first = _imread(self.files[0], 0)
        self._size = (int(first.shape[1]), int(first.shape[0]))

    def __len__(self) -> int:
        return len(self.files)

    def frame_of(self, number: int) -> int | None:
        """The 0-based frame of the annotation's frame ``number`` (None when no image has it).

        Without ``numbers`` the images are frames 1, 2, ...: ``number - 1`` (which may lie past the images:
        the reader says so).
        """
        return number - 1 if self._index is None else self._index.get(number)

    def inputs(self) -> tuple[ClipInput, ...]:
        """The frame images, in frame order."""
        return tuple(ClipInput("frame image", f) for f in self.files)

    def __iter__(self) -> Iterator[np.ndarray]:
        """Yield BGR ``uint8`` frames from frame 0.

        Raises
        ------
        OmnibenchError
            ``<file> frame N`` (1-based) for a missing or unreadable image or one of a different size.
        """
        for i, f in enumerate(self.files):
            img = _imread(f, i)
            if (img.shape[1], img.shape[0]) != self._size:
                raise OmnibenchError(f"{f} frame {i + 1}", f"image is {img.shape[1]}x{img.shape[0]}, expected "
                                     f"{self._size[0]}x{self._size[1]} like the first frame")
            yield img


class AnnotationOnlySource(ImageListSource):
    """Frames known only by number, size and rate: an annotation scored without its images.

    ``omnibench evaluate --size`` reads annotations this way (``docs/formats.md``, scoring without frames). The
    source has a length and a size, names one file per frame (the annotation files of per-frame formats, or
    nothing that exists), reads no file and cannot be iterated.

    Parameters
    ----------
    files : sequence of Path
        One name per frame, in frame order (only their stems are read).
    size : tuple of int
        ``(width, height)`` of the annotated images.
    fps : float, optional
        Frame rate; 0.0 when unknown.
    where : str
        What to name in errors.
    """

    def __init__(self, files: Sequence[Path], size: tuple[int, int], fps: float | None = None,
                 where: str = "annotation") -> None:
        if not files:
            raise OmnibenchError(where, "no frames annotated")
        self.files = [Path(f) for f in files]
        self.path = Path(where)
        self._fps = float(fps or 0.0)
        self._size = (int(size[0]), int(size[1]))
        self.numbers: tuple[int, ...] | None = None  # frame n is the annotation's frame n + 1
        self._index: dict[int, int] | None = None

    @classmethod
    def numbered(cls, count: int, size: tuple[int, int], fps: float | None = None,
                 where: str = "annotation") -> AnnotationOnlySource:
        """A source of ``count`` frames named ``000000`` ... (formats that number their frames)."""
        return cls([Path(f"{i:06d}") for i in range(count)], size, fps, where)

    def inputs(self) -> tuple[ClipInput, ...]:
        """No files: the frames are not read."""
        return ()

    def __iter__(self) -> Iterator[np.ndarray]:
        """Refuse: there are no frames to decode.

        Raises
        ------
        OmnibenchError
            Always.
        """
        raise OmnibenchError(str(self.path), "the clip was read without its frames (--size): frames cannot be "
                             "decoded; give the frames to detect on it")


def annotation_order(files: Sequence[Path]) -> list[Path]:
    """Per-frame annotation files in frame order: by the last number in the stem when every stem has one, else
    by name (the order :class:`ImageFolderSource` gives the images they belong to)."""
    numbers = [_NUMBER.findall(f.stem) for f in files]
    if all(numbers):
        return [f for _, _, f in sorted((int(n[-1]), f.name, f) for n, f in zip(numbers, files, strict=True))]
    return sorted(files, key=lambda f: f.name)


class ImageFolderSource(ImageListSource):
    """A folder of numbered images, one per frame.

    Parameters
    ----------
    path : str or Path
        The folder.
    pattern : str, optional
        Which files are frames: a glob (``in*.jpg``) or a printf pattern
        (``in%06d.jpg``). Default: every image file in the folder. Frames are ordered by
        the last number in the file name; the numbers must be consecutive unless ``numbering`` says otherwise.
    fps : float, optional
        Frame rate (image folders carry none); 0.0 when unknown.
    numbering : FrameNumbering
        Consecutive numbers (default), or frame numbers taken from the names (a sampled set), with their step.

    Raises
    ------
    OmnibenchError
        When the folder is missing or empty, or a frame number is missing (naming the
        first missing file and, for consecutive numbers, the options of a sampled set).
    """

    def __init__(self, path: str | Path, pattern: str | None = None, fps: float | None = None,
                 numbering: FrameNumbering = CONSECUTIVE) -> None:
        folder = Path(path)
        self.pattern = pattern
        self.numbering = numbering
        if not folder.is_dir():
            raise OmnibenchError(str(folder), "image folder not found")
        numbered = _numbered_files(folder, pattern, numbering)
        super().__init__([p for _, p in numbered], fps, str(folder),
                         [n for n, _ in numbered] if numbering.sampled else None)


class ArraySource(FrameSource):
    """Raw frames in one ``.npy`` file of shape ``(N, H, W, 3)``, ``uint8``, read frame by frame.

    The raw store of synthetic clips (``generate_clip(..., raw_frames=True)``; the default is
    the packed store, :class:`PackedSource`): reading a frame is one ``readinto`` (well under a
    millisecond at 1280x640), where decoding a lossless video of the same noisy frames costs
    more than most detectors. Frames are read with plain file reads, not a memory map, so
    the process holds one frame at a time whatever the clip's length.

    Parameters
    ----------
    path : str or Path
        The ``.npy`` file.
    fps : float, optional
        Frame rate (the array carries none); 0.0 when unknown.

    Raises
    ------
    OmnibenchError
        When the file is missing, has no valid ``.npy`` header, does not hold ``uint8`` frames
        of shape ``(N, H, W, 3)`` with ``N > 0``, or is shorter than its header says
        (truncated; the error names the first missing frame).
    """

    def __init__(self, path: str | Path, fps: float | None = None) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise OmnibenchError(str(self.path), "frame array not found")
        try:
            with open(self.path, "rb") as fh:
                version = np.lib.format.read_magic(fh)
                read_header = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                               else np.lib.format.read_array_header_2_0)
                shape, fortran, dtype = read_header(fh)
                self._offset = fh.tell()
        except (ValueError, OSError, EOFError, SyntaxError) as exc:
            raise OmnibenchError(str(self.path), f"not a .npy frame array: {exc}") from None
        if dtype != np.uint8 or len(shape) != 4 or shape[3] != 3 or shape[0] == 0 or fortran:
            raise OmnibenchError(str(self.path), f"expected uint8 frames of shape (N, H, W, 3), got {dtype} {shape}")
        self._count = int(shape[0])
        self._shape = tuple(int(v) for v in shape[1:])
        self._size = (self._shape[1], self._shape[0])
        self._fps = float(fps or 0.0)
        frame_bytes = int(np.prod(self._shape))
        available = (self.path.stat().st_size - self._offset) // frame_bytes
        self._complete = min(self._count, int(available))

    def inputs(self) -> tuple[ClipInput, ...]:
        """The ``.npy`` file."""
        return (ClipInput("frame store", self.path),)

    def __iter__(self) -> Iterator[np.ndarray]:
        """Yield BGR ``uint8`` frames from frame 0 (each a fresh array)."""
        with open(self.path, "rb", buffering=0) as fh:
            fh.seek(self._offset)
            for i in range(self._count):
                frame = np.empty(self._shape, dtype=np.uint8)
                if i >= self._complete or fh.readinto(memoryview(frame).cast("B")) != frame.nbytes:
                    raise OmnibenchError(f"{self.path} frame {i + 1}",
                                         f"the array ends before frame {i + 1} of {self._count} (truncated file)")
                yield frame


class PackedSource(FrameSource):
    """The packed frame store of a synthetic clip (``frames.obf``, ``docs/frames.md``), read frame by frame.

    The frames are the renderer's, byte for byte: noise-free frames stored as keyframes
    and frame differences, the clip's stored sensor noise added back on reading. Reading a
    1280x640 frame takes 1.3-2 ms (CPU); :meth:`frame` reads one frame alone.

    Parameters
    ----------
    path : str or Path
        The ``.obf`` file.
    fps : float, optional
        Frame rate (the store carries none); 0.0 when unknown.

    Raises
    ------
    OmnibenchError
        When the file is missing, not a frame store, or damaged (one line naming the file,
        and the frame when one block is damaged).
    """

    def __init__(self, path: str | Path, fps: float | None = None) -> None:
        from omnibench.clips.packed.reader import PackedReader

        self.path = Path(path)
        self._reader = PackedReader(self.path)
        self._count = len(self._reader)
        self._size = self._reader.size
        self._fps = float(fps or 0.0)

    def inputs(self) -> tuple[ClipInput, ...]:
        """The ``.obf`` file."""
        return (ClipInput("frame store", self.path),)

    def __iter__(self) -> Iterator[np.ndarray]:
        """Yield BGR ``uint8`` frames from frame 0 (each a fresh array)."""
        return iter(self._reader)

    def frame(self, i: int) -> np.ndarray:
        """Frame ``i`` (0-based) alone."""
        return self._reader.frame(i)

    def frames_at(self, indices: Iterable[int],
                  rows: Mapping[int, Collection[int] | np.ndarray] | None = None) -> Iterator[tuple[int, np.ndarray]]:
        """``(i, frame i)`` of the frames ``indices`` (ascending), each keyframe run decoded once
        (:meth:`omnibench.clips.packed.reader.PackedReader.frames_at`).

        With ``rows`` (frame index -> the rows the caller will read) only the strips of the store holding those
        rows are decoded: a frame has the bytes of the whole frame in those strips and zeros elsewhere.
        """
        return self._reader.frames_at(indices, rows)


def open_source(path: str | Path, pattern: str | None = None, fps: float | None = None,
                numbering: FrameNumbering = CONSECUTIVE) -> VideoSource | ImageFolderSource | ArraySource | PackedSource:
    """A :class:`VideoSource` for a video file, an :class:`ArraySource` for a ``.npy`` frame array,
    a :class:`PackedSource` for a packed frame store (``.obf``), an :class:`ImageFolderSource` for a folder
    (numbered as ``numbering`` says)."""
    p = Path(path)
    if p.is_dir():
        return ImageFolderSource(p, pattern, fps, numbering)
    if not p.exists():
        raise OmnibenchError(str(p), "frames not found (expected a video file, a .npy frame array, a .obf frame "
                             "store or an image folder)")
    if p.suffix.lower() == ARRAY_SUFFIX:
        return ArraySource(p, fps)
    if p.suffix.lower() == STORE_SUFFIX:
        return PackedSource(p, fps)
    return VideoSource(p)


def _imread(f: Path, index: int) -> np.ndarray:
    import cv2

    return read_image(f, cv2.IMREAD_COLOR, printable(f"{f} frame {index + 1}"), "frame image")


def _numbered_files(folder: Path, pattern: str | None, numbering: FrameNumbering) -> list[tuple[int, Path]]:
    """``(number, file)`` of the frame files of ``folder`` in frame order, checking the numbering's step."""
    if pattern and "%" in pattern:
        glob = re.sub(r"%0?\d*d", "*", pattern)
    else:
        glob = pattern
    names = [p for p in folder.iterdir() if p.is_file()
             and (fnmatch.fnmatch(p.name, glob) if glob else p.suffix.lower() in IMAGE_SUFFIXES)]
    if not names:
        raise OmnibenchError(str(folder), f"no frame images{f' matching {pattern!r}' if pattern else ''}")
    numbered: list[tuple[int, str, Path]] = []
    for p in names:
        digits = _NUMBER.findall(p.stem)
        if not digits:
            raise OmnibenchError(str(p), "frame image name has no frame number")
        numbered.append((int(digits[-1]), p.name, p))
    numbered.sort()
    step = numbering.step
    for k in range(1, len(numbered)):
        prev, cur = numbered[k - 1][0], numbered[k][0]
        if cur == prev:
            raise OmnibenchError(str(numbered[k][2]), f"frame number {cur} appears twice (also {numbered[k - 1][1]})")
        if step is not None and cur != prev + step:
            missing = _name_for(numbered[k - 1][1], prev, prev + step)
            if numbering.sampled:
                raise OmnibenchError(str(folder / missing), f"missing image after frame {k} (1-based): the file "
                                     f"numbers jump from {prev} to {cur}, not by the frame step {step}")
            found = cur - prev
            raise OmnibenchError(str(folder / missing), f"missing image after frame {k} (1-based): the file numbers "
                                 f"jump from {prev} to {cur}; for a sampled set give --frame-step {found} "
                                 f"(or --frame-numbers names; manifest frame_step / frame_numbers)")
    return [(n, p) for n, _, p in numbered]


def _name_for(example: str, number: int, new_number: int) -> str:
    """``example`` with its last number ``number`` replaced by ``new_number`` (same zero padding)."""
    matches = list(_NUMBER.finditer(Path(example).stem))
    m = matches[-1]
    digits = str(new_number).zfill(len(m.group(1)))
    return example[: m.start()] + digits + example[m.end():]
