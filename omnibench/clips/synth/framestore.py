"""Streaming writers for generated frames and label images.

Frames go one at a time to a background writer thread through a short bounded queue, so
a clip is never held in memory and encoding overlaps rendering. Three stores:

* the default, lossless and deterministic: the packed frame store ``frames.obf``
  (:mod:`omnibench.clips.packed`, ``docs/frames.md``): the noise-free frames as keyframes
  and frame differences (Zstandard), the clip's sensor-noise bank and each frame's noise
  offset; read back by :class:`omnibench.clips.sources.PackedSource`, byte for byte the
  frames the renderer produced, in 1.3-2 ms per 1280x640 frame; 16-30 MB per minute of a
  sunny or cloudy clip at 1280x640 and 10 fps (at most 135 MB for the swaying ``wind`` camera);
* ``raw=True``: the same frames raw in one ``.npy`` array (``frames.npy``, shape
  ``(N, H, W, 3)``, ``W·H·3`` bytes a frame: 1.4 GB a minute at 1280x640 and 10 fps), read
  by :class:`omnibench.clips.sources.ArraySource`; the reference the packed store is tested
  against;
* ``lossy=True`` (``sensor.lossy: true``): MPEG-4 Part 2 (``frames.mp4``, OpenCV's ``mp4v``)
  of the noisy frames, so that detectors see compression artefacts.

Label images are PNG files ``labels/000000.png`` (frame 0). A lossless store that knows
its frame count checks the free disk space first (with the size estimate of its kind)
and refuses, in one line, a clip that cannot fit instead of failing when the disk is full.
"""

from __future__ import annotations

import queue
import re
import shutil
import threading
from pathlib import Path
from types import TracebackType

import cv2
import numpy as np

from omnibench.clips.packed import codec
from omnibench.clips.packed.layout import STORE_SUFFIX
from omnibench.clips.packed.noise import SensorFrame
from omnibench.clips.packed.writer import PackedWriter, estimated_store_bytes
from omnibench.errors import OmnibenchError

_QUEUE_DEPTH = 4
_STOP = None
_NPY_HEADER_BYTES = 128  # fixed, so the final frame count can be written over the placeholder
PACKED_NAME = f"frames{STORE_SUFFIX}"
RAW_NAME = "frames.npy"
LOSSY_NAME = "frames.mp4"
#: PNG settings of the label images: zlib level 1 without PNG row filters. A label image is a few flat regions,
#: so the filters gain nothing (the files are the same size within 1 %) and cost two thirds of the encoding
#: time (7.9 -> 2.6 ms per 1280x640 label image, decoding 1.3 -> 1.0 ms; ``docs/frames.md``).
_LABEL_PNG = [cv2.IMWRITE_PNG_COMPRESSION, 1, cv2.IMWRITE_PNG_FILTER, cv2.IMWRITE_PNG_FILTER_NONE]
#: The name of a label image the store writes (frame 0 = ``000000.png``); only such files are removed as stale.
_LABEL_NAME = re.compile(r"\d{6,}\.png")


def _npy_header(count: int, size: tuple[int, int]) -> bytes:
    """A version-1.0 ``.npy`` header for ``count`` BGR ``uint8`` frames of ``size``, padded to a fixed length."""
    text = f"{{'descr': '|u1', 'fortran_order': False, 'shape': ({count}, {size[1]}, {size[0]}, 3), }}"
    body = text.ljust(_NPY_HEADER_BYTES - 10 - 1) + "\n"
    return b"\x93NUMPY\x01\x00" + len(body).to_bytes(2, "little") + body.encode("latin1")


class _ArrayWriter:
    """Appends frames to a ``.npy`` file; the header's frame count is fixed up on release."""

    def __init__(self, path: Path, size: tuple[int, int]) -> None:
        self.path, self.size, self.count = path, size, 0
        self._fh = open(path, "wb")
        self._fh.write(_npy_header(0, size))

    def write(self, frame: np.ndarray) -> None:
        self._fh.write(np.ascontiguousarray(frame, dtype=np.uint8).tobytes())
        self.count += 1

    def release(self) -> None:
        self._fh.seek(0)
        self._fh.write(_npy_header(self.count, self.size))
        self._fh.close()


def raw_store_bytes(num_frames: int, size: tuple[int, int]) -> int:
    """Bytes of the raw ``.npy`` store for ``num_frames`` frames of ``size`` ``(W, H)``."""
    return _NPY_HEADER_BYTES + num_frames * size[0] * size[1] * 3


def packed_store_bytes(num_frames: int, size: tuple[int, int], bank_shape: tuple[int, int] | None) -> int:
    """Upper estimate of the packed store's bytes (:func:`omnibench.clips.packed.writer.estimated_store_bytes`)."""
    return estimated_store_bytes(num_frames, size, bank_shape)


def check_room(out_dir: Path, needed: int) -> None:
    """Raise when ``needed`` bytes (the frames a store will write) do not fit in ``out_dir``'s free space.

    The frames a previous clip left in the folder count as free: the store replaces them.
    """
    old = [out_dir / name for name in (PACKED_NAME, RAW_NAME)]
    free = shutil.disk_usage(out_dir).free + sum(p.stat().st_size for p in old if p.is_file())
    if needed > free:
        gib = 1024 ** 3
        raise OmnibenchError(str(out_dir), f"the clip's lossless frames need {needed / gib:.1f} GiB but only "
                             f"{free / gib:.1f} GiB are free (free space, move $OMNIBENCH_CACHE to a larger disk, "
                             "generate fewer seconds or a smaller --size, or set sensor.lossy: true)")


def _open_video(path: Path, fourcc: str, fps: float, size: tuple[int, int]) -> cv2.VideoWriter | None:
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), float(fps), size)
    if writer.isOpened():
        return writer
    writer.release()
    path.unlink(missing_ok=True)
    return None


class FrameStore:
    """Write frames (BGR ``uint8``) and label images of one clip, streamed.

    Parameters
    ----------
    out_dir : Path
        Clip folder.
    fps : float
        Frame rate.
    size : tuple of int
        ``(W, H)`` of the frames.
    lossy : bool
        Write ``frames.mp4`` (lossy) instead of a lossless store.
    num_frames : int, optional
        Frames to come: a lossless store checks that they fit on the disk.
    raw : bool
        Write the raw ``frames.npy`` array instead of the packed store ``frames.obf``.
    bank_shape : tuple of int, optional
        ``(Hb, Wb)`` of the clip's noise bank (None: no sensor noise), for the packed
        store's size estimate.
    level : int
        Zstandard level of the packed store (:class:`~omnibench.clips.packed.writer.PackedWriter`).
    """

    def __init__(self, out_dir: Path, fps: float, size: tuple[int, int], lossy: bool = False,
                 num_frames: int | None = None, raw: bool = False,
                 bank_shape: tuple[int, int] | None = None, level: int = codec.LEVEL) -> None:
        self.out_dir = Path(out_dir)
        self.size = size
        self.out_dir.mkdir(parents=True, exist_ok=True)
        if num_frames is not None and not lossy:
            check_room(self.out_dir, raw_store_bytes(num_frames, size) if raw
                       else packed_store_bytes(num_frames, size, bank_shape))
        self.labels_dir = self.out_dir / "labels"
        self.labels_dir.mkdir(parents=True, exist_ok=True)
        # a previous, longer clip in the same folder must not leave frames behind; only the names a clip writes
        numbered = (p for p in self.labels_dir.glob("*.png") if _LABEL_NAME.fullmatch(p.name))
        for stale in (*numbered, *(self.out_dir / n for n in (PACKED_NAME, RAW_NAME, LOSSY_NAME))):
            stale.unlink(missing_ok=True)
        self._video: cv2.VideoWriter | _ArrayWriter | PackedWriter | None = None
        self._packed = not lossy and not raw
        if lossy:
            self._video = _open_video(self.out_dir / LOSSY_NAME, "mp4v", fps, size)
            self.frames_name = LOSSY_NAME
            if self._video is None:
                raise OmnibenchError(str(self.out_dir / LOSSY_NAME), "this OpenCV build cannot write mp4v video")
        elif raw:
            self._video = _ArrayWriter(self.out_dir / RAW_NAME, size)
            self.frames_name = RAW_NAME
        else:
            self._video = PackedWriter(self.out_dir / PACKED_NAME, size, level=level)
            self.frames_name = PACKED_NAME
        self._queue: queue.Queue = queue.Queue(maxsize=_QUEUE_DEPTH)
        self._error: BaseException | None = None
        self._count = 0
        self._thread = threading.Thread(target=self._drain, name="frame-writer", daemon=True)
        self._thread.start()

    def write(self, frame: SensorFrame | np.ndarray, labels: np.ndarray | None) -> None:
        """Queue one frame and its label image (blocks while the writer is behind).

        ``frame`` is a :class:`SensorFrame` (the packed store keeps its noise-free image and
        noise window, the others its noisy image) or a final BGR frame without a noise model.
        """
        if self._error is not None:
            raise self._error
        if not isinstance(frame, SensorFrame):
            frame = SensorFrame(np.asarray(frame))
        shape = frame.clean.shape
        if shape[:2] != (self.size[1], self.size[0]):
            raise OmnibenchError(f"frame {self._count}", f"frame is {shape[1]}x{shape[0]}, "
                                 f"the store was opened for {self.size[0]}x{self.size[1]}")
        self._queue.put((self._count, frame, labels))
        self._count += 1

    def _drain(self) -> None:
        while True:
            item = self._queue.get()
            if item is _STOP:
                return
            if self._error is not None:
                continue
            index, frame, labels = item
            try:
                self._video.write(frame if self._packed else frame.image)
                if labels is not None:
                    self._imwrite(self.labels_dir / f"{index:06d}.png", labels)
            except BaseException as exc:  # surfaced by write()/close() in the caller's thread
                self._error = exc

    @staticmethod
    def _imwrite(path: Path, image: np.ndarray) -> None:
        if not cv2.imwrite(str(path), image, _LABEL_PNG):
            raise OmnibenchError(str(path), "cannot write PNG image")

    def close(self) -> None:
        """Flush the queue, finish the video and re-raise any writer error."""
        if self._thread.is_alive():
            self._queue.put(_STOP)
            self._thread.join()
        if self._video is not None:
            self._video.release()
            self._video = None
        if self._error is not None:
            raise self._error

    def __enter__(self) -> FrameStore:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
