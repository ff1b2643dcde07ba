"""The image a tracker works in: its size, whether x wraps, and seam-aware differences.

``docs/reconstructions.md#erp-seam`` (RECON): every tracker keeps its state in
*unwrapped* x, compares positions with the short-way-round difference
``wrap(dx) = ((dx + W/2) mod W) - W/2`` (:func:`omnibench.camera.seam.wrapped_dx`) and
reports ``x mod W``. Gate sizes are given for ``W = 1280`` and scale with the width.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from omnibench.camera.seam import Box, wrap_x, wrapped_dx
from omnibench.detectors.base import DetectorOutput
from omnibench.errors import OmnibenchError

#: Image width at which the pixel sizes of the tracker parameters are given (``docs/reconstructions.md#search-region``).
REFERENCE_WIDTH = 1280.0


@dataclass(frozen=True, slots=True)
class FrameGeometry:
    """Size and periodicity of the detector image a tracker is fed.

    Parameters
    ----------
    width, height : int
        ``DetectorOutput.image_size``.
    periodic : bool
        True for ERP images (x wraps at ``width``).
    """

    width: int
    height: int
    periodic: bool

    @classmethod
    def of(cls, output: DetectorOutput) -> FrameGeometry:
        """The geometry of one detector output."""
        w, h = output.image_size
        if w <= 0 or h <= 0:
            raise OmnibenchError(f"frame {output.frame_index}", f"image size {output.image_size} is not positive")
        return cls(int(w), int(h), bool(output.periodic))

    @property
    def period(self) -> float | None:
        """The period of x (``width``) for ERP images, None otherwise."""
        return float(self.width) if self.periodic else None

    @property
    def scale(self) -> float:
        """``width / 1280``: the factor applied to pixel-sized parameters."""
        return self.width / REFERENCE_WIDTH

    def dx(self, a: float, b: float) -> float:
        """``a - b`` along x, the short way round the seam for ERP images."""
        return wrapped_dx(a, b, self.period)

    def unwrap_near(self, x: float, reference: float) -> float:
        """The copy of ``x`` (shifted by a multiple of W) closest to the unwrapped ``reference``."""
        return reference + self.dx(x, reference)

    def wrap(self, x: float) -> float:
        """``x mod W`` for ERP images; ``x`` unchanged otherwise."""
        return wrap_x(x, self.width) if self.periodic else x

    def contains(self, x: float, y: float) -> bool:
        """True if the point lies inside the image (x always does for ERP images)."""
        inside_y = 0.0 <= y < self.height
        return inside_y if self.periodic else inside_y and 0.0 <= x < self.width


@dataclass(frozen=True, slots=True)
class BoxShape:
    """A box stored relative to its centre, so it can follow a moving or coasting track.

    Parameters
    ----------
    dx, dy : float
        Left/top edge minus the centre (``-w/2, -h/2`` for a detection's own centre).
    w, h : float
        Width and height.
    """

    dx: float
    dy: float
    w: float
    h: float

    @classmethod
    def around(cls, box: Box, centre: tuple[float, float], geometry: FrameGeometry) -> BoxShape:
        """The shape of ``box`` relative to ``centre`` (seam-aware along x)."""
        return cls(geometry.dx(box.x, centre[0]), box.y - centre[1], box.w, box.h)

    def at(self, centre: tuple[float, float], geometry: FrameGeometry) -> Box:
        """The box placed around ``centre``, x wrapped into ``[0, W)`` for ERP images."""
        return Box(geometry.wrap(centre[0] + self.dx), centre[1] + self.dy, self.w, self.h)


def check_detections(output: DetectorOutput, where: str) -> None:
    """Raise :class:`OmnibenchError` naming the frame and detection if a centre or box is not finite."""
    for j, d in enumerate(output.detections):
        values = (*d.centre, *d.box.as_tuple())
        if not all(math.isfinite(v) for v in values):
            raise OmnibenchError(f"{where} frame {output.frame_index} detection {j}", f"non-finite centre or box {values}")
        if d.box.w < 0 or d.box.h < 0:
            raise OmnibenchError(f"{where} frame {output.frame_index} detection {j}", f"negative box size {d.box}")
