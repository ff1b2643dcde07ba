"""Con3-R: RGB background with sensitivity delta, morphology, blob grouping (Kim, Yeom, Joo 2011), reconstructed.

[P] Sec. V-C compares against this method by citation; its abstract names the parts
(RGB background model with a sensitivity parameter, morphology, blob labelling and
grouping); omnibench reconstructs the formulas (RECON, ``docs/reconstructions.md#con3-r``;
the parts are from the abstract).

Audit against that reconstruction: its steps 1-5 are implemented as written. On a
static textured scene with sensor noise sigma = 2 the raw foreground after the 8-frame
group covers 3e-7 of the pixels (the test allows 1e-5) and nothing survives the back end
(``tests/detectors/test_con_static_noise.py``). On the sunny scene (seed 1, frames 10-299)
90 % of its false positives lie within 8 px of an annotated object without their centre on
it: the short group background leaves a ghost trailing every moving object by about
``N v`` px (``docs/reconstructions.md#con3-r``), 6 % are cast shadows, 5 % the static background. Kept as
reconstructed; ``model = running`` is the long-memory variant.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

import cv2
import numpy as np
from pydantic import Field

from omnibench import registry
from omnibench.camera.seam import Box, align_to, union_box, wrap_x
from omnibench.clips.model import ClipInfo
from omnibench.detectors.base import Detection
from omnibench.detectors.pipeline import (
    BACKEND_PARAMETERS,
    PipelineDetector,
    with_common_parameters,
)
from omnibench.detectors.temporal import open_then_close

BackgroundModel = Literal["mean", "minmax", "running"]


@registry.detectors.register("con3")
@with_common_parameters
class Con3Detector(PipelineDetector):
    """Con3-R (Kim 2011, reconstructed): RGB group background, sensitivity delta, opening/closing, blob grouping.

    ``docs/reconstructions.md#con3-r``. Background per pixel and channel from the last ``group_frames`` frames
    (the "little group"): ``mean`` (foreground if ``max_c |I_c - B_c| > delta``),
    ``minmax`` (W4 style: outside ``[min_c - delta, max_c + delta]`` in any channel), or
    the long-memory ``running`` variant (``B <- (1 - a) B + a I`` on background pixels,
    initialised from the first frame). The first frame of a clip has an empty mask.
    An opening then a closing (``morph_iterations`` times each, ``kernel_size`` square;
    default: 3x3 once) replace the back end's erode/dilate; blobs pass the common ``C_p > T_h`` filter (and
    optionally an area filter), then blobs whose boxes, grown by ``group_gap`` px,
    overlap are merged into one group = one detection (union-find, seam-aware).

    Parameters
    ----------
    model : {"mean", "minmax", "running"}
        Background model.
    group_frames : int
        ``N``: frames of the group background (``mean`` and ``minmax``).
    delta : int
        Sensitivity ``delta`` (gray levels per channel; camera dependent).
    running_rate : float
        ``a`` of the ``running`` model.
    min_area : int
        ``A_min``: blobs with fewer foreground pixels are dropped (0 = only ``C_p > T_h``).
    group_gap : int or None
        ``g``: box growth for grouping, px; None = no grouping.
    """

    display_name = "Con3 (Kim 2011, reconstructed)"
    method_kind = "reconstruction"
    #: The area filter and the grouping act on the back end's detections (:meth:`refine`).
    backend_parameters = BACKEND_PARAMETERS | {"min_area", "group_gap"}

    def __init__(
        self,
        *,
        model: BackgroundModel = "mean",
        group_frames: Annotated[int, Field(ge=1, le=255)] = 8,
        delta: Annotated[int, Field(ge=0, le=254)] = 25,
        running_rate: Annotated[float, Field(gt=0, le=1)] = 0.02,
        min_area: Annotated[int, Field(ge=0)] = 0,
        group_gap: Annotated[int, Field(ge=0)] | None = 3,
        **common: Any,
    ) -> None:
        super().__init__(**common)
        self.model = model
        self.group_frames = group_frames
        self.delta = delta
        self.running_rate = running_rate
        self.min_area = min_area
        self.group_gap = group_gap
        self._ring: np.ndarray | None = None
        self._sum: np.ndarray | None = None
        self._count = 0
        self._running: np.ndarray | None = None
        self._periodic = False

    def start(self, info: ClipInfo) -> None:
        """Forget the frame group and the running background."""
        self._ring = self._sum = self._running = None
        self._count = 0
        self._periodic = info.periodic

    def morphology(self, mask: np.ndarray) -> np.ndarray:
        """Opening then closing (``docs/reconstructions.md#con3-r``)."""
        return open_then_close(mask, self.back.kernel, self.back.morph_iterations)

    def foreground(self, image: np.ndarray, frame_index: int) -> tuple[np.ndarray, int]:
        """Pixels differing by more than ``delta`` from the background in any channel."""
        pixels = image if image.ndim == 3 else image[..., None]
        if self.model == "running":
            return self._running_foreground(pixels), frame_index
        if self._ring is None:
            self._ring = np.zeros((self.group_frames, *pixels.shape), np.uint8)
            self._sum = np.zeros(pixels.shape, np.int32)
        if self.model == "mean":
            return self._mean_foreground(pixels), frame_index
        if self._count == 0:
            mask = np.zeros(pixels.shape[:2], np.uint8)
        else:
            group = self._ring[: min(self._count, self.group_frames)]
            low = group.min(axis=0).astype(np.int16) - self.delta
            high = group.max(axis=0).astype(np.int16) + self.delta
            outside = (pixels < low) | (pixels > high)
            mask = np.where(outside.any(axis=2), np.uint8(255), np.uint8(0))
        slot = self._count % self.group_frames
        if self._count >= self.group_frames:
            self._sum -= self._ring[slot]
        self._ring[slot] = pixels
        self._sum += pixels
        self._count += 1
        return mask, frame_index

    def _mean_foreground(self, pixels: np.ndarray) -> np.ndarray:
        """The ``mean`` model's mask of one frame, and the frame into the group (one compiled pass, :mod:`.con3_kernel`)."""
        from omnibench.detectors.con3_kernel import mean_step

        height, width, channels = pixels.shape
        mask = np.empty((height, width), np.uint8)
        seen = min(self._count, self.group_frames)
        mean_step(np.ascontiguousarray(pixels).reshape(-1, channels), self._ring.reshape(self.group_frames, -1, channels),
                  self._sum.reshape(-1, channels), self._count, np.float32(1.0 / seen) if seen else np.float32(0.0),
                  np.float32(self.delta), mask.reshape(-1))
        self._count += 1
        return mask

    def _running_foreground(self, pixels: np.ndarray) -> np.ndarray:
        if self._running is None:
            self._running = pixels.astype(np.float32)
            return np.zeros(pixels.shape[:2], np.uint8)
        mask = _any_channel_above(cv2.absdiff(pixels.astype(np.float32), self._running), self.delta)
        cv2.accumulateWeighted(pixels.astype(np.float32), self._running, self.running_rate,
                               mask=cv2.bitwise_not(mask))
        return mask

    def refine(self, detections: tuple[Detection, ...], width: int) -> tuple[Detection, ...]:
        """Area filter, then merge blobs whose grown boxes overlap (``docs/reconstructions.md#con3-r``)."""
        kept = [d for d in detections if d.area >= self.min_area]
        if self.group_gap is None or len(kept) < 2:
            return tuple(kept)
        return tuple(group_detections(kept, self.group_gap, width if self._periodic else None))


def _any_channel_above(difference: np.ndarray, delta: int) -> np.ndarray:
    """255 where ``max_c difference_c > delta`` (``float32`` ``H x W x C``, or ``H x W`` for one channel)."""
    largest = difference
    if difference.ndim == 3 and difference.shape[2] > 1:
        height, width, channels = difference.shape
        largest = cv2.reduce(difference.reshape(-1, channels), 1, cv2.REDUCE_MAX).reshape(height, width)
    return cv2.threshold(largest, delta, 255, cv2.THRESH_BINARY)[1].astype(np.uint8)


def group_detections(detections: list[Detection], gap: int, width: int | None) -> list[Detection]:
    """Merge detections whose boxes, grown by ``gap`` px on every side, overlap (union-find).

    A group's box is the union of its members' boxes, its contour length and area the
    sums of theirs; boxes are compared across the ERP seam when ``width`` is given.
    """
    n = len(detections)
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(n):
        for j in range(i + 1, n):
            if _grown_overlap(detections[i].box, detections[j].box, gap, width):
                parent[find(i)] = find(j)
    groups: dict[int, list[Detection]] = {}
    for i, det in enumerate(detections):
        groups.setdefault(find(i), []).append(det)
    out = []
    for members in groups.values():
        if len(members) == 1:
            out.append(members[0])
            continue
        box = union_box([m.box for m in members], width)
        cx, cy = box.centre
        bx, by = box.bottom_centre
        if width is not None:
            cx, bx = wrap_x(cx, width), wrap_x(bx, width)
        out.append(Detection(box=box, centre=(cx, cy), bottom_centre=(bx, by),
                             contour_length=sum(m.contour_length for m in members),
                             area=sum(m.area for m in members)))
    out.sort(key=lambda d: (d.box.y, d.box.x, d.box.w, d.box.h))
    return out


def _grown_overlap(a: Box, b: Box, gap: int, width: int | None) -> bool:
    b = align_to(b, a, width)
    return (a.x - gap < b.x + b.w + gap and b.x - gap < a.x + a.w + gap
            and a.y - gap < b.y + b.h + gap and b.y - gap < a.y + a.h + gap)
