"""Crops of a clip's processing images around failure cases, with context and the frame number.

A crop is centred on the case's box and :data:`CONTEXT` times its larger side wide (at least
:data:`MIN_SIDE_PX` pixels of the processing image), so the surroundings show what the
detector saw; it is scaled to :data:`CROP_PX` pixels, the box drawn in the colour of its kind
(the overlay's FN and FP colours, :mod:`omnibench.reporting.render`) and the frame number
written in its corner. On an ERP image a crop continues across the seam.
"""

from __future__ import annotations

import cv2
import numpy as np

from omnibench.errors import OmnibenchError
from omnibench.reporting.failures import FN, FailureCase
from omnibench.reporting.render import FN_BGR, FP_BGR

#: The crop's side as a multiple of the box's larger side.
CONTEXT = 4.0
#: The smallest crop side in processing-image pixels.
MIN_SIDE_PX = 48
#: Side of every crop as written, pixels.
CROP_PX = 168
#: JPEG quality of the crops.
JPEG_QUALITY = 88


def crop_window(case: FailureCase, shape: tuple[int, int], periodic: bool) -> tuple[np.ndarray, np.ndarray]:
    """``(rows, cols)`` of the processing image (``shape`` = ``(height, width)``) that the crop of ``case`` shows.

    ``image[np.ix_(rows, cols)]`` is the patch :func:`crop_patch` scales; on an ERP image the columns continue
    across the seam, elsewhere the edge pixels repeat.
    """
    height, width = shape
    x0, y0, side = _square(case)
    cols = np.arange(x0, x0 + side)
    cols = np.mod(cols, width) if periodic else np.clip(cols, 0, width - 1)
    rows = np.clip(np.arange(y0, y0 + side), 0, height - 1)
    return rows, cols


def crop_case(image: np.ndarray, case: FailureCase, periodic: bool) -> np.ndarray:
    """The crop of ``case`` from its frame's processing image (BGR ``uint8``, :data:`CROP_PX` square)."""
    rows, cols = crop_window(case, image.shape[:2], periodic)
    return crop_patch(image[np.ix_(rows, cols)], case)


def crop_patch(patch: np.ndarray, case: FailureCase) -> np.ndarray:
    """The crop of ``case`` from its patch (the pixels of :func:`crop_window`): scaled, boxed and numbered."""
    x, y, w, h = case.box
    x0, y0, side = _square(case)
    scale = CROP_PX / side
    out = cv2.resize(patch, (CROP_PX, CROP_PX), interpolation=cv2.INTER_LINEAR if scale < 2 else cv2.INTER_NEAREST)
    colour = FN_BGR if case.kind == FN else FP_BGR
    bx0, by0 = round((x - x0) * scale), round((y - y0) * scale)
    bx1, by1 = round((x + w - x0) * scale), round((y + h - y0) * scale)
    cv2.rectangle(out, (bx0 - 2, by0 - 2), (bx1 + 1, by1 + 1), colour, 2, cv2.LINE_8)
    text = f"frame {case.frame}"
    cv2.putText(out, text, (4, CROP_PX - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(out, text, (4, CROP_PX - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (255, 255, 255), 1, cv2.LINE_AA)
    return out


def _square(case: FailureCase) -> tuple[int, int, int]:
    """``(x0, y0, side)``: the crop's square in processing-image pixels, centred on the case's box."""
    x, y, w, h = case.box
    side = max(MIN_SIDE_PX, round(CONTEXT * max(w, h)))
    cx, cy = x + w / 2, y + h / 2
    return round(cx - side / 2), round(cy - side / 2), side


def jpeg(image: np.ndarray, where: str) -> bytes:
    """``image`` as JPEG bytes.

    Raises
    ------
    OmnibenchError
        The encoder failed (named at ``where``).
    """
    ok, data = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
    if not ok:
        raise OmnibenchError(where, "JPEG encoding of a failure-case crop failed")
    return data.tobytes()
