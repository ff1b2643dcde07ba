"""The composition every built-in detector shares: front end -> foreground -> back end.

Spec ``algorithms.md`` §1 (pipeline of [P] Fig. 6) and §2 ("only the foreground
extraction differs"). A concrete detector implements :meth:`PipelineDetector.start`
(new clip) and :meth:`PipelineDetector.foreground` (one processing image -> mask);
everything else — gamma, ERP conversion, morphology, the ``C_p > T_h`` filter, boxes,
seam merge and the per-stage timing — happens here, identically for all of them.
"""

from __future__ import annotations

import time
from abc import abstractmethod
from typing import Annotated

import cv2
import numpy as np
from pydantic import Field

from omnibench.clips.model import ClipInfo
from omnibench.detectors.backend import BackEnd
from omnibench.detectors.base import Detection, Detector, DetectorOutput
from omnibench.detectors.frontend import FrontEnd
from omnibench.shared_parameters import share_parameters

# Typed parameters shared by every detector (PipelineDetector.__init__; see with_common_parameters).
Gamma = Annotated[float, Field(gt=0, le=10)]
ProcessingWidth = Annotated[int, Field(ge=16, le=16384, multiple_of=2)] | None
MorphIterations = Annotated[int, Field(ge=0, le=10)]
KernelSize = Annotated[int, Field(ge=1, le=15)]
MinContourLength = Annotated[int, Field(ge=0)]

#: numpydoc text of the shared parameters, inserted into every detector's docstring.
COMMON_PARAMETERS_DOC = """\
gamma : float
    Gamma of the front-end LUT ([P] Eq. 1–2; not given in [P], RECON default 1.5).
processing_width : int or None
    Width of the processing image (ERP: height = width / 2; perspective: the frame's aspect
    ratio); None = 1280 for dual-fisheye clips (spec §4.6, RECON) and the frame's own size
    for equirect and perspective clips.
grayscale : bool
    Convert the processing image to grayscale before foreground extraction.
morph_iterations : int
    ``m``: erosions then dilations of the mask ([P] Sec. III-B; RECON default 1).
kernel_size : int
    Side of the square structuring element (RECON default 3).
min_contour_length : int
    ``T_h``: blobs are kept iff their traced contour has more than ``T_h`` pixels
    ([P] Sec. III-C: 7).
"""


def with_common_parameters(cls: type) -> type:
    """Class decorator: the shared parameters join ``cls.__init__``'s signature and docstring.

    A detector's ``__init__`` declares only its own keyword parameters and hands
    ``**common`` on to :class:`PipelineDetector`. The registry reads a component's
    parameters from its ``__init__`` signature and type hints, so the decorator gives
    ``__init__`` the flat signature (own parameters, then :class:`PipelineDetector`'s
    typed shared ones with their defaults) and appends :data:`COMMON_PARAMETERS_DOC` to
    the class docstring.
    """
    return share_parameters(cls, PipelineDetector.__init__, COMMON_PARAMETERS_DOC, "common")


class PipelineDetector(Detector):
    """Front end + foreground extraction + back end, with per-stage timing.

    Parameters
    ----------
    gamma, processing_width, grayscale, morph_iterations, kernel_size, min_contour_length
        See :data:`COMMON_PARAMETERS_DOC`.
    """

    #: Subclasses whose masks may hold values other than 0 and 255 (shadows) set this.
    binarise_mask: bool = False

    def __init__(
        self,
        *,
        gamma: Gamma = 1.5,
        processing_width: ProcessingWidth = None,
        grayscale: bool = False,
        morph_iterations: MorphIterations = 1,
        kernel_size: KernelSize = 3,
        min_contour_length: MinContourLength = 7,
    ) -> None:
        self.front = FrontEnd(gamma=gamma, processing_width=processing_width, grayscale=grayscale)
        self.back = BackEnd(morph_iterations=morph_iterations, kernel_size=kernel_size,
                            min_contour_length=min_contour_length)

    def reset(self, info: ClipInfo) -> None:
        """Start a clip: rebuild the front end and a fresh foreground model."""
        self.front.reset(info)
        self.start(info)

    @abstractmethod
    def start(self, info: ClipInfo) -> None:
        """Create a fresh foreground model for a clip (no state may survive from the last)."""

    @abstractmethod
    def foreground(self, image: np.ndarray, frame_index: int) -> tuple[np.ndarray, int] | None:
        """Foreground mask of the processing image and the frame index it belongs to.

        Returns None while a look-ahead detector is still filling its buffer.
        """

    def morphology(self, mask: np.ndarray) -> np.ndarray:
        """The back end's erode^m / dilate^m; the reconstructions substitute their own."""
        return self.back.morphology(mask)

    def refine(self, detections: tuple[Detection, ...], width: int) -> tuple[Detection, ...]:
        """Post-process the back end's detections (Con3 groups them); identity by default."""
        return detections

    def process(self, frame: np.ndarray, frame_index: int) -> DetectorOutput | None:
        """Run the whole pipeline on one BGR frame (see :class:`~omnibench.detectors.base.Detector`)."""
        image, stage_ms = self.front.prepare(frame, frame_index)
        start = time.perf_counter()
        result = self.foreground(image, frame_index)
        if result is None:
            return None
        mask, index = result
        if self.binarise_mask:  # drop the shadow label (127): [P] Eq. 8 is binary
            mask = cv2.threshold(mask, 254, 255, cv2.THRESH_BINARY)[1]
        stage_ms["background"] = (time.perf_counter() - start) * 1000.0
        return self._finish(mask, index, stage_ms)

    def _finish(self, mask: np.ndarray, frame_index: int, stage_ms: dict[str, float]) -> DetectorOutput:
        start = time.perf_counter()
        mask = self.morphology(mask)
        stage_ms["morphology"] = (time.perf_counter() - start) * 1000.0
        start = time.perf_counter()
        periodic = self.front.periodic
        height, width = mask.shape[:2]
        detections = self.refine(self.back.detections(mask, periodic), width)
        stage_ms["contours"] = (time.perf_counter() - start) * 1000.0
        return DetectorOutput(frame_index=frame_index, mask=mask, detections=detections,
                              image_size=(width, height), periodic=periodic, stage_ms=stage_ms)
