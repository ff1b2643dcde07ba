"""The composition every built-in detector shares: front end -> foreground -> back end.

[P] Fig. 6 (the pipeline) and Sec. V-C ("similar experimental environments": only the
foreground extraction differs, ``docs/reconstructions.md#comparison-methods``). A concrete detector implements :meth:`PipelineDetector.start`
(new clip) and :meth:`PipelineDetector.foreground` (one processing image -> mask);
everything else — gamma, ERP conversion, morphology, the ``C_p > T_h`` filter, boxes,
seam merge and the per-stage timing — happens here, identically for all of them.

A frame passes in three steps: the front end (:meth:`FrontEnd.prepare_frame`, a
:class:`~omnibench.detectors.frontend.PreparedFrame`), the foreground model
(:meth:`PipelineDetector.foreground_of`: the stateful, costly part, a :class:`Foreground`) and
the back end (:meth:`PipelineDetector.backend_pass`: morphology, contours, refinement; stateless),
which gives the frame's :class:`~omnibench.detectors.base.DetectorOutput`;
:meth:`PipelineDetector.foreground_pass` is the first two. Detectors whose
:attr:`PipelineDetector.front_end_settings` are equal see the same processing image, so a run
prepares each frame once per distinct setting; detectors of one class whose parameters differ
only in :attr:`PipelineDetector.backend_parameters` compute the same foreground, so a parameter
sweep runs the foreground model once per frame and the back end once per variant
(``omnibench.runner.clip_pass``, ``docs/internals.md``).
"""

from __future__ import annotations

import time
from abc import abstractmethod
from dataclasses import dataclass, field
from typing import Annotated, ClassVar

import cv2
import numpy as np
from pydantic import Field

from omnibench.clips.model import ClipInfo
from omnibench.detectors.backend import BackEnd
from omnibench.detectors.base import Detection, Detector, DetectorOutput
from omnibench.detectors.frontend import FrontEnd, FrontEndSettings, PreparedFrame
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
    ratio); None = 1280 for dual-fisheye clips (``docs/reconstructions.md#processing-resolution``, RECON) and the frame's own size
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


#: The shared parameters that act only on the foreground mask (the back end, [P] Secs. III-B and III-C).
BACKEND_PARAMETERS: frozenset[str] = frozenset({"morph_iterations", "kernel_size", "min_contour_length"})


@dataclass(frozen=True)
class Foreground:
    """The first half of a frame's pass: the foreground mask and the times of the stages that made it.

    Parameters
    ----------
    mask : ndarray
        Binary ``uint8`` foreground mask of the processing image (never written to afterwards).
    frame_index : int
        The frame the mask belongs to (earlier than the frame just fed for a look-ahead detector).
    stage_ms : dict
        Wall times (ms) of the front-end stages and of ``background``.
    """

    mask: np.ndarray
    frame_index: int
    stage_ms: dict[str, float] = field(default_factory=dict)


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
    #: Morphology and the ``C_p > T_h`` filter act on the mask only; a subclass whose :meth:`refine` or
    #: :meth:`morphology` reads parameters of its own adds them (see :attr:`Detector.backend_parameters`).
    backend_parameters: ClassVar[frozenset[str]] = BACKEND_PARAMETERS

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

    @property
    def front_end_settings(self) -> FrontEndSettings | None:
        """The settings of this detector's front end (gamma, processing width, grayscale; [P] Fig. 6).

        None for a subclass that replaces :meth:`process` or :meth:`foreground_pass` (it reads raw
        frames its own way, so it is never handed a shared front-end image).
        """
        cls = type(self)
        if cls.process is not PipelineDetector.process or cls.foreground_pass is not PipelineDetector.foreground_pass:
            return None
        return self.front.settings

    def process(self, frame: np.ndarray, frame_index: int) -> DetectorOutput | None:
        """Run the whole pipeline on one BGR frame (see :class:`~omnibench.detectors.base.Detector`)."""
        return self.process_prepared(self.front.prepare_frame(frame, frame_index))

    def process_prepared(self, prepared: PreparedFrame) -> DetectorOutput | None:
        """Foreground model and back end on a prepared frame (the output :meth:`process` gives for it)."""
        result = self.foreground_of(prepared)
        return None if result is None else self.backend_pass(result)

    def flush(self) -> list[DetectorOutput]:
        """Outputs of the frames a look-ahead detector still holds at the end of a clip."""
        return [self.backend_pass(result) for result in self.flush_foreground()]

    def foreground_pass(self, frame: np.ndarray, frame_index: int) -> Foreground | None:
        """Front end and foreground model on one BGR frame; None while a look-ahead detector fills up."""
        return self.foreground_of(self.front.prepare_frame(frame, frame_index))

    def foreground_of(self, prepared: PreparedFrame) -> Foreground | None:
        """The foreground model on a prepared frame; None while a look-ahead detector fills up.

        ``prepared`` may come from this detector's front end or from one the runner shares between
        detectors with equal :attr:`front_end_settings`; it is left as it was (its stage times are copied).
        """
        stage_ms = dict(prepared.stage_ms)
        frame_index = prepared.frame_index
        start = time.perf_counter()
        result = self.foreground(prepared.image, frame_index)
        if result is None:
            return None
        mask, index = result
        if self.binarise_mask:  # drop the shadow label (127): [P] Eq. 8 is binary
            mask = cv2.threshold(mask, 254, 255, cv2.THRESH_BINARY)[1]
        stage_ms["background"] = (time.perf_counter() - start) * 1000.0
        return Foreground(mask, index, stage_ms)

    def flush_foreground(self) -> list[Foreground]:
        """Foregrounds still pending at the end of a clip (look-ahead detectors override this)."""
        return []

    def backend_pass(self, result: Foreground) -> DetectorOutput:
        """Morphology, contours and refinement of a foreground; ``result`` is left as it was.

        Its stage times are copied into the output, so each detector sharing one foreground
        reports the front-end and ``background`` times of the foreground it was given plus its own
        back-end times: what the configuration costs per frame (timing rule: ``docs/internals.md``,
        Runner).
        """
        return self._finish(result.mask, result.frame_index, dict(result.stage_ms))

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
