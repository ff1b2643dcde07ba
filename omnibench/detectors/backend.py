"""The shared detector back end: morphology, contour-length filter, boxes, seam merge.

[P] Secs. III-B and III-C; [P] Fig. 6 steps 4–7. The foreground mask of
any detector is eroded ``m`` times and dilated ``m`` times, each blob's outer contour
is traced (Suzuki–Abe, ``cv2.findContours(RETR_EXTERNAL, CHAIN_APPROX_NONE)``), blobs
with ``C_p = len(contour) > T_h`` are kept and located by the centre of their
circumscribing rectangle (``p_det``). On a periodic (ERP) image, a blob cut in two by
the seam at ``x = 0 == W`` is one detection (``docs/reconstructions.md#erp-seam``, RECON).
"""

from __future__ import annotations

import cv2
import numpy as np

from omnibench.camera.seam import Box, union_box, wrap_x
from omnibench.detectors.base import Detection


def structuring_element(size: int) -> np.ndarray:
    """Square ``size x size`` structuring element (RECON: [P] gives no kernel; default 3)."""
    return cv2.getStructuringElement(cv2.MORPH_RECT, (size, size))


def erode_dilate(mask: np.ndarray, iterations: int, kernel: np.ndarray) -> np.ndarray:
    """Erode ``iterations`` times, then dilate as many times ([P] Sec. III-B).

    Equal to an opening with ``iterations`` iterations ([P] Sec. III-B; a test checks it).
    ``iterations = 0`` returns the mask unchanged.
    """
    if iterations == 0:
        return mask
    eroded = cv2.erode(mask, kernel, iterations=iterations)
    return cv2.dilate(eroded, kernel, iterations=iterations)


def trace_contours(mask: np.ndarray) -> list[np.ndarray]:
    """Outer contours of the blobs of a binary mask, every border pixel kept ([P] Sec. III-C)."""
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    return list(contours)


def contour_length(contour: np.ndarray) -> int:
    """``C_p`` of [P] Sec. III-C: the number of traced contour pixels (not ``arcLength``)."""
    return len(contour)


class BackEnd:
    """Morphology and blob extraction shared by every detector.

    Parameters
    ----------
    morph_iterations : int
        ``m``: erosions then dilations ([P] Sec. III-B; RECON default 1).
    kernel_size : int
        Side of the square structuring element (RECON default 3).
    min_contour_length : int
        ``T_h``: a blob is kept iff ``C_p > T_h`` ([P] Sec. III-C: 7).
    """

    def __init__(self, morph_iterations: int = 1, kernel_size: int = 3, min_contour_length: int = 7) -> None:
        self.morph_iterations = morph_iterations
        self.kernel = structuring_element(kernel_size)
        self.min_contour_length = min_contour_length

    def morphology(self, mask: np.ndarray) -> np.ndarray:
        """Erode then dilate ``m`` times."""
        return erode_dilate(mask, self.morph_iterations, self.kernel)

    def detections(self, mask: np.ndarray, periodic: bool) -> tuple[Detection, ...]:
        """Blobs of ``mask`` with ``C_p > T_h``, as detections sorted by box (top, left).

        Parameters
        ----------
        mask : ndarray
            Binary ``uint8`` mask (0 / 255).
        periodic : bool
            True for ERP images: blobs touching both vertical edges in neighbouring rows
            are merged and their contour length is re-traced on the joined blob.
        """
        contours = trace_contours(mask)
        width = mask.shape[1]
        out: list[Detection] = []
        seam_groups: list[list[np.ndarray]] = []
        if periodic and contours and _touches_both_edges(mask):
            contours, seam_groups = _split_seam_groups(contours, mask.shape)
        for contour in contours:
            if len(contour) > self.min_contour_length:
                out.append(_detection(contour, mask, width if periodic else None))
        for group in seam_groups:
            merged = _merged_detection(group, mask, self.min_contour_length)
            if merged is not None:
                out.append(merged)
        out.sort(key=lambda d: (d.box.y, d.box.x, d.box.w, d.box.h))
        return tuple(out)


def _touches_both_edges(mask: np.ndarray) -> bool:
    return bool(cv2.countNonZero(mask[:, :1]) and cv2.countNonZero(mask[:, -1:]))


def _detection(contour: np.ndarray, mask: np.ndarray, width: int | None) -> Detection:
    x, y, w, h = cv2.boundingRect(contour)
    box = Box(float(x), float(y), float(w), float(h))
    return _make_detection(box, len(contour), _blob_area([(contour, 0)], mask, x, y, w, h), width)


def _make_detection(box: Box, c_p: int, area: float, width: int | None) -> Detection:
    cx, cy = box.centre
    bx, by = box.bottom_centre
    if width is not None:
        cx, bx = wrap_x(cx, width), wrap_x(bx, width)
    return Detection(box=box, centre=(cx, cy), bottom_centre=(bx, by), contour_length=c_p, area=area)


def _blob_area(pieces: list[tuple[np.ndarray, int]], mask: np.ndarray, x: int, y: int, w: int, h: int) -> float:
    """Foreground pixels inside the filled outer contour(s), counted in the bounding box.

    ``pieces`` are ``(contour, dx)``: contours drawn shifted by ``dx`` into a patch whose
    column ``i`` is image column ``(x + i) mod W``.
    """
    fill = np.zeros((h, w), np.uint8)
    for contour, dx in pieces:
        cv2.drawContours(fill, [contour], -1, 255, thickness=cv2.FILLED, offset=(dx - x, -y))
    return float(cv2.countNonZero(cv2.bitwise_and(fill, _wrapped_crop(mask, x, y, w, h))))


def _wrapped_crop(mask: np.ndarray, x: int, y: int, w: int, h: int) -> np.ndarray:
    width = mask.shape[1]
    if x + w <= width:
        return mask[y:y + h, x:x + w]
    return np.concatenate([mask[y:y + h, x:], mask[y:y + h, : x + w - width]], axis=1)


def _split_seam_groups(
    contours: list[np.ndarray], shape: tuple[int, int]
) -> tuple[list[np.ndarray], list[list[np.ndarray]]]:
    """Separate contours joined across the seam (8-connectivity) from the rest.

    Returns the contours that are not joined to another one across the seam, and the
    groups (two or more contours, or one contour reaching both edges) that are.
    """
    height, width = shape
    left: dict[int, np.ndarray] = {}
    right: dict[int, np.ndarray] = {}
    for i, contour in enumerate(contours):
        xs = contour[:, 0, 0]
        if xs.min() == 0:
            left[i] = _edge_rows(contour, 0, height)
        if xs.max() == width - 1:
            right[i] = _edge_rows(contour, width - 1, height)
    parent = {i: i for i in set(left) | set(right)}

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    joined: set[int] = set()
    for li, lrows in left.items():
        near = lrows.copy()
        near[1:] |= lrows[:-1]
        near[:-1] |= lrows[1:]
        for ri, rrows in right.items():
            if np.any(near & rrows):
                joined.update((li, ri))
                parent[find(li)] = find(ri)
    groups: dict[int, list[np.ndarray]] = {}
    for i in sorted(joined):
        groups.setdefault(find(i), []).append(contours[i])
    rest = [c for i, c in enumerate(contours) if i not in joined]
    return rest, list(groups.values())


def _edge_rows(contour: np.ndarray, column: int, height: int) -> np.ndarray:
    rows = np.zeros(height, dtype=bool)
    pts = contour[:, 0, :]
    rows[pts[pts[:, 0] == column, 1]] = True
    return rows


def _merged_detection(group: list[np.ndarray], mask: np.ndarray, min_contour_length: int) -> Detection | None:
    """One detection for a blob cut by the seam; ``C_p`` re-traced on the joined blob."""
    width = mask.shape[1]
    rects = [cv2.boundingRect(c) for c in group]
    # Pieces starting in the left half continue the ones at the right edge: shift them by +W.
    shifts = [width if x + w / 2.0 < width / 2.0 else 0 for (x, _, w, _) in rects]
    boxes = [Box(float(x + s), float(y), float(w), float(h)) for (x, y, w, h), s in zip(rects, shifts, strict=True)]
    box = union_box(boxes, None)
    if box.w >= width:  # the blob runs all the way round: one band, x undefined
        box = Box(0.0, box.y, float(width), box.h)
        c_p = sum(len(c) for c in group)
        x, y, w, h = 0, int(box.y), width, int(box.h)
        pieces = [(c, 0) for c in group]
    else:
        x, y, w, h = (int(v) for v in box.as_tuple())
        pieces = list(zip(group, shifts, strict=True))
        c_p = _joined_contour_length(pieces, x, y, w, h)
        box = box.normalised(width)
    if c_p <= min_contour_length:
        return None
    area = _blob_area(pieces, mask, x % width, y, w, h)
    return _make_detection(box, c_p, area, width)


def _joined_contour_length(pieces: list[tuple[np.ndarray, int]], x: int, y: int, w: int, h: int) -> int:
    patch = np.zeros((h, w), np.uint8)
    for contour, dx in pieces:
        cv2.drawContours(patch, [contour], -1, 255, thickness=cv2.FILLED, offset=(dx - x, -y))
    return max(len(c) for c in trace_contours(patch))
