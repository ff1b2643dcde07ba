"""Per-clip input checks shared by every tracker: frame order and a fixed image geometry."""

from __future__ import annotations

from omnibench.detectors.base import DetectorOutput
from omnibench.errors import OmnibenchError
from omnibench.trackers.geometry import FrameGeometry, check_detections


class FrameClock:
    """Checks that frames arrive in increasing order at one image size, and measures ``dt``.

    Parameters
    ----------
    where : str
        Name used in error messages (the tracker's registered name).
    """

    def __init__(self, where: str) -> None:
        self.where = where
        self.geometry: FrameGeometry | None = None
        self.last_frame: int | None = None

    def reset(self) -> None:
        """Forget the clip: the next frame may have any index and size."""
        self.geometry = None
        self.last_frame = None

    def advance(self, output: DetectorOutput) -> tuple[FrameGeometry, float]:
        """Validate ``output`` and return its geometry and the step ``dt`` in frames (1 for the first).

        Raises
        ------
        OmnibenchError
            If the frame index does not increase, the image size or periodicity changes
            within the clip, or a detection is not finite.
        """
        where = f"{self.where} frame {output.frame_index}"
        geometry = FrameGeometry.of(output)
        if self.geometry is not None and geometry != self.geometry:
            raise OmnibenchError(where, f"image geometry changed from {self.geometry} to {geometry} within a clip")
        if self.last_frame is not None and output.frame_index <= self.last_frame:
            raise OmnibenchError(where, f"frame index does not increase (previous frame {self.last_frame})")
        check_detections(output, self.where)
        dt = 1.0 if self.last_frame is None else float(output.frame_index - self.last_frame)
        self.geometry = geometry
        self.last_frame = output.frame_index
        return geometry, dt
