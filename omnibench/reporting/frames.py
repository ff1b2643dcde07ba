"""A few frames of a clip as the detector saw them, read and converted only where they are wanted.

The overlay strip of the report ([P] Fig. 14) draws four frames of a clip. Reading the clip from
its start and bringing every frame to the processing image (dual-fisheye -> ERP remap, resize)
up to the last of them costs a remap per frame of the clip; :func:`frames_at` converts only the
frames asked for, and reads a frame source with random access (``frame(i)``: the packed store of
synthetic clips, ``docs/frames.md``) at those frames alone when that is cheaper than reading the
clip in a row. The images are those of :func:`omnibench.reporting.render.processing_frames`,
byte for byte (the store's frames do not depend on the read order).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterator

import cv2
import numpy as np

from omnibench.camera.dualfisheye import ErpConverter
from omnibench.clips.model import Clip

#: One frame of the packed store read alone costs about this many frames read in a row (keyframe and the
#: differences after it; measured on a 1280x640 synthetic clip: about 75 ms against 5 ms).
RANDOM_ACCESS_COST = 16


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

    Only these frames are converted. A frame source with random access is read at these frames alone
    when they are few (fewer than the frames up to the last of them over :data:`RANDOM_ACCESS_COST`);
    otherwise the clip is read in a row from its start up to the last of them. Indices past the
    clip's end are not yielded.
    """
    wanted = sorted({int(i) for i in indices if i >= 0})
    if not wanted:
        return
    prepare = processing_image(clip, image_size)
    reader = getattr(clip.open_frames, "frame", None)
    if callable(reader) and len(wanted) * RANDOM_ACCESS_COST < wanted[-1] + 1:
        for index in wanted:
            if index >= clip.info.num_frames:
                return
            yield index, prepare(reader(index))
        return
    targets = set(wanted)
    for index, frame in enumerate(clip.frames()):
        if index > wanted[-1]:
            return
        if index in targets:
            yield index, prepare(frame)
