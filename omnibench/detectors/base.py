"""The detector interface and the values a detector produces.

[P] Sec. III: a detector turns a frame into a foreground mask and a list of moving
objects, each located by the centre of its circumscribing rectangle (``p_det``).
Every detector in omnibench, the paper's and the baselines alike, implements
:class:`Detector`; the runner calls :meth:`Detector.reset` at the start of every clip
so that no state leaks between clips.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar, Literal

import numpy as np

from omnibench.camera.seam import Box
from omnibench.clips.model import ClipInfo

if TYPE_CHECKING:
    from omnibench.detectors.frontend import FrontEndSettings, PreparedFrame

#: What a detector or tracker is (:attr:`Detector.method_kind`).
MethodKind = Literal["paper", "reconstruction", "baseline", "other"]


@dataclass(frozen=True, slots=True)
class Detection:
    """One detected moving object.

    Parameters
    ----------
    box : Box
        Circumscribing rectangle in the detector's image (``DetectorOutput.image_size``),
        periodic-x convention when the image is ERP.
    centre : tuple of float
        ``p_det`` of [P] Sec. III-C: the box centre, x wrapped into ``[0, W)``.
    bottom_centre : tuple of float
        Bottom centre of the box (ground contact, ``docs/reconstructions.md#ground-distance``), x wrapped into ``[0, W)``.
    contour_length : int
        ``C_p``: number of traced outer-contour pixels ([P] Sec. III-C).
    area : float
        Foreground pixel count of the blob.
    score : float
        Confidence in ``[0, 1]``; 1 for detectors without one.
    """

    box: Box
    centre: tuple[float, float]
    bottom_centre: tuple[float, float]
    contour_length: int
    area: float
    score: float = 1.0


@dataclass(frozen=True, slots=True)
class DetectorOutput:
    """What a detector returns for one frame.

    Parameters
    ----------
    frame_index : int
        0-based index of the frame these detections belong to (a detector with
        look-ahead, such as Con2, reports an earlier frame than the one just fed).
    mask : ndarray
        Foreground mask, ``uint8`` ``H x W`` in ``{0, 255}``, in the detector's image.
    detections : tuple of Detection
        Detected objects.
    image_size : tuple of int
        ``(width, height)`` of the image the mask and boxes refer to.
    periodic : bool
        True when that image is ERP (x wraps at ``width``).
    stage_ms : dict
        Wall time of each stage in milliseconds (``gamma``, ``erp``, ``background``,
        ``morphology``, ``contours`` ...).
    """

    frame_index: int
    mask: np.ndarray
    detections: tuple[Detection, ...]
    image_size: tuple[int, int]
    periodic: bool
    stage_ms: dict[str, float] = field(default_factory=dict)


class Detector(ABC):
    """Base class of all detectors.

    Subclasses take their parameters as typed keyword arguments of ``__init__`` (the
    registry reads them for ``omnibench list`` and config validation) and document
    them in a numpydoc docstring whose first line is the one-line summary.
    """

    #: Display name used in reports (reconstructions say so).
    display_name: str = ""
    #: What the method is: ``paper`` ([P]'s own), ``reconstruction`` (a method rebuilt from its paper, ``docs/reconstructions.md#comparison-methods``
    #: and ``#detectors-of-the-related-papers``, RECON), ``baseline`` (an off-the-shelf method); ``other`` for components from other packages.
    method_kind: MethodKind = "other"
    #: Frames of look-ahead: ``process`` for frame t returns the output of frame t - latency.
    latency: int = 0
    #: Parameters that act only after the foreground mask (``docs/sweeps.md``, shared foreground pass): detectors of one
    #: class whose parameters differ only in these can share one front end and foreground model per frame
    #: (:meth:`omnibench.detectors.pipeline.PipelineDetector.foreground_pass`). Empty: nothing is shared.
    backend_parameters: ClassVar[frozenset[str]] = frozenset()

    @abstractmethod
    def reset(self, info: ClipInfo) -> None:
        """Forget everything and prepare for a new clip described by ``info``."""

    @abstractmethod
    def process(self, frame: np.ndarray, frame_index: int) -> DetectorOutput | None:
        """Process one BGR ``uint8`` frame; None while a look-ahead detector is filling up."""

    @property
    def front_end_settings(self) -> FrontEndSettings | None:
        """The settings of the shared front end this detector reads its frames through ([P] Fig. 6).

        None (the default): the detector reads raw frames (:meth:`process`). A detector that
        returns settings also implements :meth:`process_prepared`, and the runner may hand it a
        front-end image computed once for every detector of a pass with equal settings
        (``docs/internals.md``, Runner).
        """
        return None

    def process_prepared(self, prepared: PreparedFrame) -> DetectorOutput | None:
        """:meth:`process` for a frame whose front-end image is computed already (same output).

        Only called when :attr:`front_end_settings` is not None and equals ``prepared.settings``;
        ``prepared.image`` is shared with other detectors and must not be written to.
        """
        raise NotImplementedError(f"{type(self).__name__} reads raw frames (front_end_settings is None)")

    def flush(self) -> list[DetectorOutput]:
        """Outputs still pending at the end of a clip (look-ahead detectors only)."""
        return []
