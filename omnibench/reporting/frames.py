"""A few frames of a clip as the detector saw them, read and converted only where they are wanted.

The overlay strip of the report ([P] Fig. 14) draws four frames of a clip, the failure-case galleries
crop a few hundred small patches (``docs/gallery.md``). Reading the clip from its start and bringing
every frame to the processing image (dual-fisheye -> ERP remap, resize) up to the last of them costs
a remap per frame of the clip; :func:`frames_at` converts only the frames asked for, and
:func:`regions_at` only the pixels of the patches asked for. Frames are read through
:func:`raw_frames_at`: the packed store of synthetic clips (``docs/frames.md``) decodes each keyframe
run once, up to the last frame wanted in it, and adds the sensor noise to the wanted frames alone. The
images are those of :func:`omnibench.reporting.render.processing_frames`, byte for byte (the store's
frames do not depend on the read order).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Collection, Iterator, Mapping, Sequence

import cv2
import numpy as np

from omnibench.camera.dualfisheye import ErpConverter
from omnibench.clips.model import Clip

#: One frame of the packed store read alone costs about this many frames read in a row (keyframe and the
#: differences after it; measured on a 1280x640 synthetic clip: about 75 ms against 5 ms).
RANDOM_ACCESS_COST = 16
#: ``(rows, cols)`` of a processing image: the pixels ``image[np.ix_(rows, cols)]`` of a patch.
Window = tuple[np.ndarray, np.ndarray]


def processing_image(clip: Clip, image_size: tuple[int, int]) -> Callable[[np.ndarray], np.ndarray]:
    """The function that brings a frame of ``clip`` to the detector's processing image of ``image_size``.

    Dual-fisheye frames are converted to ERP with the clip's converter (lens calibration and zenith
    rotation, :func:`omnibench.clips.camera.converter_for`); every frame is then resized to ``image_size``.
    """
    size = (int(image_size[0]), int(image_size[1]))
    converter = None
    if clip.info.projection == "dual_fisheye":
        from omnibench.clips.camera import converter_for

        converter = converter_for(clip.info, size)

    def prepare(frame: np.ndarray) -> np.ndarray:
        if converter is not None:
            frame = _to_erp(converter, frame)
        if (frame.shape[1], frame.shape[0]) != size:
            frame = cv2.resize(frame, size, interpolation=cv2.INTER_AREA)
        return frame

    return prepare


def _to_erp(converter: ErpConverter, frame: np.ndarray) -> np.ndarray:
    """``converter.convert(frame)``; without a blend band as the one ``cv2.remap`` it equals byte for byte.

    The converter's compiled remap loop pays off over a clip, but loading it costs more than the
    few frames of a strip (``docs/internals.md``, Camera: the loop returns exactly ``cv2.remap``'s bytes).
    """
    width, height = converter.calib.frame_size
    if converter.blend_deg or frame.shape[:2] != (height, width):
        return converter.convert(frame)  # the blend band, or the converter's error for a frame of another size
    map1, map2 = converter.maps
    return cv2.remap(frame, map1, map2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)


def frames_at(clip: Clip, image_size: tuple[int, int], indices: Collection[int]) -> Iterator[tuple[int, np.ndarray]]:
    """``(index, processing image)`` of the frames ``indices`` of ``clip``, in ascending order.

    Only these frames are converted and only the frames they need are read (:func:`raw_frames_at`).
    Indices past the clip's end are not yielded.
    """
    prepare = processing_image(clip, image_size)
    for index, frame in raw_frames_at(clip, indices):
        yield index, prepare(frame)


def regions_at(clip: Clip, image_size: tuple[int, int],
               windows: Mapping[int, Sequence[Window]]) -> Iterator[tuple[int, list[np.ndarray]]]:
    """``(index, patches)`` of the frames in ``windows``, in ascending order: the pixels ``np.ix_(rows, cols)`` of
    each window of that frame's processing image, byte for byte, converting only those pixels where it can
    (:func:`processing_region`). Indices past the clip's end are not yielded.

    Where the windows are remapped alone and the frame source reads chosen rows (``frames_at(indices, rows)``: the
    packed store decodes only the strips holding them, ``docs/frames.md``), each frame is read only in the source
    rows its windows' remap reads (:func:`source_rows`) and the strips holding them; the patches are the same bytes.
    """
    take = processing_region(clip, image_size)
    select = getattr(clip.open_frames, "frames_at", None)
    converter = _window_converter(clip, image_size)
    rows: dict[int, np.ndarray] | None = None
    if converter is not None and callable(select) and "rows" in inspect.signature(select).parameters:
        ys = np.ascontiguousarray(converter.maps[0][..., 1])  # the y plane, read window by window
        height = int(converter.calib.frame_size[1])
        rows = {index: source_rows(ys, at, height) for index, at in windows.items()}
    for index, frame in raw_frames_at(clip, windows, rows):
        yield index, [take(frame, r, c) for r, c in windows[index]]


def source_rows(map1: np.ndarray, windows: Sequence[Window], height: int) -> np.ndarray:
    """Rows of a source frame of ``height`` rows, ascending, that hold every row ``cv2.remap`` with the fixed-point
    map ``map1`` (``CV_16SC2``: integer ``x, y`` per output pixel; or its ``y`` plane alone, ``(H, W)``) reads for
    the output pixels of ``windows``.

    Bilinear interpolation reads rows ``y`` and ``y + 1`` of each output pixel; a window takes every row from the
    least ``y`` of its pixels to the greatest ``y + 1``, inside the frame (rows outside it are the constant
    border). That range can hold a few rows the remap does not read (a window whose pixels come from two lenses),
    never fewer: on the main job's crops it gives the same strips of the frame store as the rows read one by one
    (``docs/frames.md``, Strips), for a fraction of the work.
    """
    ys = map1[..., 1] if map1.ndim == 3 else map1
    need = np.zeros(height, bool)
    for rows, cols in windows:
        y = _window(ys, rows, cols)
        if y.size:
            need[max(int(y.min()), 0):min(int(y.max()) + 2, height)] = True
    return np.flatnonzero(need)


def _window_converter(clip: Clip, image_size: tuple[int, int]) -> ErpConverter | None:
    """The clip's converter when :func:`processing_region` remaps windows alone (a dual-fisheye clip converted at
    the processing size without a blend band), else None."""
    if clip.info.projection != "dual_fisheye":
        return None
    from omnibench.clips.camera import converter_for

    size = (int(image_size[0]), int(image_size[1]))
    converter = converter_for(clip.info, size)
    if converter.blend_deg or converter.maps[1].shape[:2] != (size[1], size[0]):
        return None
    return converter


def processing_region(clip: Clip, image_size: tuple[int, int]) -> Callable[[np.ndarray, np.ndarray, np.ndarray],
                                                                           np.ndarray]:
    """``take(frame, rows, cols)``: ``processing_image(clip, image_size)(frame)[np.ix_(rows, cols)]``.

    A dual-fisheye frame converted at the processing size without a blend band is remapped at those pixels
    alone (``cv2.remap`` computes each output pixel from its own map entries, so the patch is the same bytes
    as the whole image's); any other clip converts the whole frame first.
    """
    size = (int(image_size[0]), int(image_size[1]))
    converter = _window_converter(clip, size)
    if converter is not None:
        map1, map2 = converter.maps
        width, height = converter.calib.frame_size
        alone = converter

        def take(frame: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
            if frame.shape[:2] != (height, width):
                return alone.convert(frame)  # the converter's error for a frame of another size
            return cv2.remap(frame, _window(map1, rows, cols), _window(map2, rows, cols), cv2.INTER_LINEAR,
                             borderMode=cv2.BORDER_CONSTANT)

        return take
    prepare = processing_image(clip, size)
    return lambda frame, rows, cols: _window(prepare(frame), rows, cols)


def _window(image: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """``image[np.ix_(rows, cols)]`` as a contiguous array (taken axis by axis: several times faster)."""
    return np.ascontiguousarray(image.take(rows, axis=0).take(cols, axis=1))


def raw_frames_at(clip: Clip, indices: Collection[int],
                  rows: Mapping[int, np.ndarray] | None = None) -> Iterator[tuple[int, np.ndarray]]:
    """``(index, frame)`` of the frames ``indices`` of ``clip`` as stored, in ascending order.

    With ``rows`` (only for a source whose ``frames_at`` takes them) a frame is read only in the rows
    ``rows[index]`` (and what the source reads with them; the rest may be zeros).

    A frame source that reads chosen frames itself (``frames_at``: the packed store decodes each keyframe run
    once, up to the last frame wanted in it) does so; one with random access alone (``frame(i)``) is read at
    these frames alone when they are few (fewer than the frames up to the last of them over
    :data:`RANDOM_ACCESS_COST`); otherwise the clip is read in a row from its start up to the last of them.
    Indices past the clip's end are not yielded.
    """
    wanted = sorted({int(i) for i in indices if i >= 0})
    if not wanted:
        return
    select = getattr(clip.open_frames, "frames_at", None)
    if callable(select):
        chosen = [i for i in wanted if i < clip.info.num_frames]
        for index, frame in (select(chosen) if rows is None else select(chosen, rows=rows)):
            yield int(index), frame
        return
    reader = getattr(clip.open_frames, "frame", None)
    if callable(reader) and len(wanted) * RANDOM_ACCESS_COST < wanted[-1] + 1:
        for index in wanted:
            if index >= clip.info.num_frames:
                return
            yield index, reader(index)
        return
    targets = set(wanted)
    for index, frame in enumerate(clip.frames()):
        if index > wanted[-1]:
            return
        if index in targets:
            yield index, frame
