"""[S2]'s blob features: size, aspect ratio, width and solidity of a detected object ([S2] Sec. IV-A).

RECON (``docs/s2.md``): size is the blob's foreground pixel count (``Detection.area``), aspect ratio
its box's width over height, width the box width in pixels, solidity the foreground pixels of the box
over the area of their convex hull. The SVM reads ``log`` size, ``log`` aspect ratio and ``log`` width
(positive quantities spanning orders of magnitude) and solidity as it is.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from omnibench.detectors.base import Detection

#: The feature columns, in order.
FEATURE_NAMES: tuple[str, ...] = ("log_area", "log_aspect", "log_width", "solidity")


def _box_mask(mask: np.ndarray, detection: Detection, periodic: bool) -> np.ndarray:
    """The foreground of ``mask`` inside the detection's box (columns wrapped across the seam when periodic)."""
    box = detection.box
    h_img, w_img = mask.shape[:2]
    x0, y0 = int(math.floor(box.x)), max(0, int(math.floor(box.y)))
    x1, y1 = int(math.ceil(box.x + box.w)), min(h_img, int(math.ceil(box.y + box.h)))
    if periodic:
        cols = np.arange(x0, max(x1, x0 + 1)) % w_img
    else:
        cols = np.arange(max(0, x0), min(w_img, max(x1, x0 + 1)))
    return mask[y0:max(y1, y0 + 1)][:, cols]


def solidity(mask: np.ndarray, detection: Detection, periodic: bool) -> float:
    """Foreground pixels of the box over the area of their convex hull (1 for an empty or one-pixel blob)."""
    crop = _box_mask(mask, detection, periodic)
    ys, xs = np.nonzero(crop)
    if len(xs) < 3:
        return 1.0
    points = np.stack([xs, ys], axis=1).astype(np.int32)
    hull = cv2.convexHull(points)
    hull_area = float(cv2.contourArea(hull)) + 0.5 * float(cv2.arcLength(hull, True)) + 1.0  # pixel-centre hull
    return float(min(1.0, len(xs) / hull_area))


def blob_features(mask: np.ndarray, detection: Detection, periodic: bool) -> np.ndarray:
    """The feature vector of one detection (:data:`FEATURE_NAMES`), float32.

    Parameters
    ----------
    mask : ndarray
        The detector's foreground mask (``uint8``, ``{0, 255}``) of the frame.
    detection : Detection
        One detection of that frame.
    periodic : bool
        True when the image is ERP (the box may continue across the seam).
    """
    box = detection.box
    width = max(float(box.w), 1.0)
    height = max(float(box.h), 1.0)
    area = max(float(detection.area), 1.0)
    return np.array([math.log(area), math.log(width / height), math.log(width),
                     solidity(mask, detection, periodic)], dtype=np.float32)


def features_of(mask: np.ndarray, detections: tuple[Detection, ...], periodic: bool) -> np.ndarray:
    """The ``(n, 4)`` feature matrix of a frame's detections."""
    if not detections:
        return np.zeros((0, len(FEATURE_NAMES)), dtype=np.float32)
    return np.stack([blob_features(mask, d, periodic) for d in detections])
