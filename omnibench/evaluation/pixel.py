"""CDnet per-pixel confusion and metrics (``docs/metrics.md``).

The rules follow the official changedetection.net utilities (``Comparator.cpp`` and
``Stats.py``): for every evaluated frame a foreground mask is compared with the
CDnet-coded label image,

* label 170 (unknown motion), label 85 (outside the ROI) and pixels outside the ROI
  mask are not counted;
* label 255 is positive; every other counted label (0 static, 50 hard shadow) is
  negative;
* a pixel labelled 50 that is detected as foreground is a false positive and also a
  *shadow error*.

Confusions are summed over the frames of a clip, the seven metrics are computed once
per clip, and a set of clips is summarised by the plain mean of the per-clip metrics
(CDnet averages videos within a category, then categories).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

from omnibench.errors import OmnibenchError

if TYPE_CHECKING:
    import pandas as pd

#: CDnet label codes.
LABEL_STATIC = 0
LABEL_SHADOW = 50
LABEL_OUTSIDE_ROI = 85
LABEL_UNKNOWN = 170
LABEL_MOTION = 255

#: The seven CDnet metrics, in the order of the official ``stats.txt``.
CDNET_METRICS: tuple[str, ...] = ("recall", "specificity", "fpr", "fnr", "pwc", "precision", "f_measure")


@dataclass(frozen=True, slots=True)
class CdnetMetrics:
    """The seven CDnet metrics of one confusion (NaN where a denominator is zero).

    Parameters
    ----------
    recall : float
        ``TP / (TP + FN)``.
    specificity : float
        ``TN / (TN + FP)``.
    fpr : float
        ``FP / (FP + TN)``.
    fnr : float
        ``FN / (TP + FN)``.
    pwc : float
        Percentage of wrong classifications ``100 (FN + FP) / (TP + FN + FP + TN)``.
    precision : float
        ``TP / (TP + FP)``.
    f_measure : float
        ``2 Precision Recall / (Precision + Recall)``.
    """

    recall: float
    specificity: float
    fpr: float
    fnr: float
    pwc: float
    precision: float
    f_measure: float

    def to_dict(self) -> dict[str, float]:
        """The metrics as a plain dict (NaN kept)."""
        return asdict(self)


@dataclass
class PixelConfusion:
    """Accumulator of the CDnet pixel confusion of one clip (``docs/metrics.md``).

    Feed it frame by frame with :meth:`add`; read the counts or :meth:`metrics`.
    Two accumulators add up with ``+`` (counts are summed, never rates).

    Parameters
    ----------
    tp, fp, fn, tn : int
        Pixel counts.
    shadow_errors : int
        Pixels labelled 50 (hard shadow) that were detected as foreground (also in ``fp``).
    shadow_pixels : int
        Counted pixels labelled 50 (the denominator of CDnet's FPR-S).
    frames : int
        Frames added.
    """

    tp: int = 0
    fp: int = 0
    fn: int = 0
    tn: int = 0
    shadow_errors: int = 0
    shadow_pixels: int = 0
    frames: int = 0

    def add(self, mask: np.ndarray, labels: np.ndarray, roi: np.ndarray | None = None, *, where: str = "labels") -> None:
        """Add one frame.

        Parameters
        ----------
        mask : ndarray
            Foreground mask ``H x W``: ``uint8`` with 255 = foreground (the official
            comparator's WHITE; any other value, e.g. a shadow value 127, is background)
            or ``bool``.
        labels : ndarray
            CDnet-coded label image (0, 50, 85, 170, 255), at any resolution: it is
            resized to the mask with nearest-neighbour interpolation. A 3-channel
            label image is read from its first channel.
        roi : ndarray, optional
            Region of interest (non-zero = evaluated), resized like ``labels``.
        where : str
            Location used in error messages (file and frame).

        Raises
        ------
        OmnibenchError
            If the mask or labels are not 2-D images.
        """
        fg = _foreground(mask, where)
        scored = ScoredLabels.of(labels, roi, (fg.shape[1], fg.shape[0]), where)
        tp, fp, fn, tn, shadow_errors, shadow_pixels = scored.counts(fg)
        self.tp += tp
        self.fp += fp
        self.fn += fn
        self.tn += tn
        self.shadow_errors += shadow_errors
        self.shadow_pixels += shadow_pixels
        self.frames += 1

    def __add__(self, other: PixelConfusion) -> PixelConfusion:
        return PixelConfusion(self.tp + other.tp, self.fp + other.fp, self.fn + other.fn, self.tn + other.tn,
                              self.shadow_errors + other.shadow_errors, self.shadow_pixels + other.shadow_pixels,
                              self.frames + other.frames)

    def metrics(self) -> CdnetMetrics:
        """The seven CDnet metrics of the summed confusion."""
        return cdnet_metrics(self.tp, self.fp, self.fn, self.tn)

    @property
    def fpr_shadow(self) -> float:
        """CDnet's FPR-S: shadow errors over shadow pixels (NaN without shadow pixels)."""
        return _ratio(self.shadow_errors, self.shadow_pixels)

    def to_dict(self) -> dict[str, int]:
        """The counts as a plain dict."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, int]) -> PixelConfusion:
        """Inverse of :meth:`to_dict`."""
        return cls(**{k: int(data[k]) for k in cls.__dataclass_fields__})


@dataclass(frozen=True, eq=False)
class ScoredLabels:
    """The pixels of one label image that a mask of a given size is scored on (``docs/metrics.md``, pixel).

    Everything :meth:`PixelConfusion.add` derives from the label image and the ROI alone, computed once
    so that several masks of the same frame and size (the detectors of one pass over a clip) are
    scored against it without repeating it. The masks are ``uint8`` 0 / 255 images of the mask size.

    Parameters
    ----------
    counted : ndarray
        255 where a pixel is counted (label neither 170 nor 85, inside the ROI).
    positive : ndarray
        255 where a counted pixel is labelled 255 (motion).
    shadow : ndarray
        255 where a counted pixel is labelled 50 (hard shadow).
    n_counted, n_positive, n_shadow : int
        The number of non-zero pixels of each mask.
    """

    counted: np.ndarray
    positive: np.ndarray
    shadow: np.ndarray
    n_counted: int
    n_positive: int
    n_shadow: int

    @classmethod
    def of(cls, labels: np.ndarray, roi: np.ndarray | None, size: tuple[int, int], where: str) -> ScoredLabels:
        """The scored pixels of ``labels`` (and ``roi``, both resized as in :meth:`PixelConfusion.add`) at ``size = (w, h)``.

        Raises
        ------
        OmnibenchError
            If the labels or the ROI are not 2-D images.
        """
        import cv2

        lab = np.ascontiguousarray(_fit(_single_channel(labels, where), size))
        counted = ((lab != LABEL_UNKNOWN) & (lab != LABEL_OUTSIDE_ROI))
        if roi is not None:
            counted &= _fit(_single_channel(roi, where), size) != 0
        positive = counted & (lab == LABEL_MOTION)
        shadow = counted & (lab == LABEL_SHADOW)
        counted_u8, positive_u8, shadow_u8 = (np.where(m, np.uint8(255), np.uint8(0)) for m in (counted, positive, shadow))
        return cls(counted_u8, positive_u8, shadow_u8, int(cv2.countNonZero(counted_u8)),
                   int(cv2.countNonZero(positive_u8)), int(cv2.countNonZero(shadow_u8)))

    def counts(self, foreground: np.ndarray) -> tuple[int, int, int, int, int, int]:
        """``(tp, fp, fn, tn, shadow_errors, shadow_pixels)`` of a foreground of the mask size.

        ``foreground`` is ``bool`` or ``uint8`` with non-zero = foreground (:func:`_foreground`'s
        decision already taken).
        """
        import cv2

        fg = np.ascontiguousarray(foreground)
        if fg.dtype == bool:
            fg = fg.view(np.uint8)  # 0 / 1
        fg_counted = cv2.bitwise_and(fg, self.counted)
        n_fg = int(cv2.countNonZero(fg_counted))
        tp = int(cv2.countNonZero(cv2.bitwise_and(fg_counted, self.positive)))
        shadow_errors = int(cv2.countNonZero(cv2.bitwise_and(fg, self.shadow)))
        return (tp, n_fg - tp, self.n_positive - tp, self.n_counted - n_fg - self.n_positive + tp,
                shadow_errors, self.n_shadow)

    def confusion(self, frame: int, mask: np.ndarray, where: str) -> tuple[int, ...]:
        """One row of the per-frame confusion table (:data:`PIXEL_COLUMNS`), as :func:`frame_confusion` gives it.

        Raises
        ------
        OmnibenchError
            If ``mask`` is not a 2-D image of the size these labels were fitted to.
        """
        fg = _foreground(mask, where)
        if fg.shape != self.counted.shape:
            raise OmnibenchError(where, f"foreground mask is {fg.shape[1]}x{fg.shape[0]}, the labels were fitted to "
                                 f"{self.counted.shape[1]}x{self.counted.shape[0]}")
        return (frame, *self.counts(fg))


def cdnet_metrics(tp: int, fp: int, fn: int, tn: int) -> CdnetMetrics:
    """Recall, Specificity, FPR, FNR, PWC, Precision and F-measure (``Stats.py`` formulas, ``docs/metrics.md``)."""
    recall = _ratio(tp, tp + fn)
    precision = _ratio(tp, tp + fp)
    if math.isnan(recall) or math.isnan(precision) or recall + precision == 0:
        f_measure = math.nan
    else:
        f_measure = 2.0 * precision * recall / (precision + recall)
    return CdnetMetrics(
        recall=recall,
        specificity=_ratio(tn, tn + fp),
        fpr=_ratio(fp, fp + tn),
        fnr=_ratio(fn, tp + fn),
        pwc=100.0 * _ratio(fn + fp, tp + fn + fp + tn),
        precision=precision,
        f_measure=f_measure,
    )


def average_metrics(per_clip: Iterable[CdnetMetrics], categories: Sequence[str] | None = None) -> CdnetMetrics:
    """Average per-clip metrics as CDnet does: mean per category, then mean of the categories.

    Parameters
    ----------
    per_clip : iterable of CdnetMetrics
        Metrics of each clip (each from that clip's summed confusion).
    categories : sequence of str, optional
        Category of each clip; None = one category (the plain mean over clips).

    Returns
    -------
    CdnetMetrics
        The averaged metrics; a clip whose metric is NaN is left out of that metric's mean.
    """
    items = list(per_clip)
    if not items:
        raise ValueError("average_metrics needs at least one clip")
    cats = list(categories) if categories is not None else [""] * len(items)
    if len(cats) != len(items):
        raise ValueError("one category per clip is needed")
    table = np.array([[getattr(m, k) for k in CDNET_METRICS] for m in items], dtype=float)
    cat_means = [_nanmean(table[[i for i, c in enumerate(cats) if c == cat]]) for cat in dict.fromkeys(cats)]
    overall = _nanmean(np.vstack(cat_means))
    return CdnetMetrics(*(float(v) for v in overall))


def _nanmean(rows: np.ndarray) -> np.ndarray:
    rows = np.atleast_2d(rows)
    valid = ~np.isnan(rows)
    counts = valid.sum(axis=0)
    sums = np.where(valid, rows, 0.0).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)


def _ratio(num: float, den: float) -> float:
    return float(num) / float(den) if den else math.nan


def mask_size(mask: np.ndarray, where: str) -> tuple[int, int]:
    """``(w, h)`` of a foreground mask (raise at ``where`` unless it is a 2-D image)."""
    shape = np.shape(mask)
    if len(shape) != 2:
        raise OmnibenchError(where, f"foreground mask must be a 2-D image, got shape {tuple(shape)}")
    return int(shape[1]), int(shape[0])


def _foreground(mask: np.ndarray, where: str) -> np.ndarray:
    mask = np.asarray(mask)
    if mask.ndim != 2:
        raise OmnibenchError(where, f"foreground mask must be a 2-D image, got shape {mask.shape}")
    if mask.dtype == bool:
        return mask
    motion: np.ndarray = mask == LABEL_MOTION
    return motion


def _single_channel(image: np.ndarray, where: str) -> np.ndarray:
    image = np.asarray(image)
    if image.ndim == 3:
        image = image[..., 0]
    if image.ndim != 2:
        raise OmnibenchError(where, f"label/ROI image must be 2-D, got shape {image.shape}")
    if image.dtype == bool:
        image = image.astype(np.uint8) * 255
    return image


def _fit(image: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Resize ``image`` to ``size = (w, h)`` with nearest neighbour (no-op when equal)."""
    import cv2

    if (image.shape[1], image.shape[0]) == size:
        return image
    return cv2.resize(np.ascontiguousarray(image), size, interpolation=cv2.INTER_NEAREST)


#: Columns of the per-frame confusion table a detect job records (``pixels.parquet``).
PIXEL_COLUMNS = ("frame", "tp", "fp", "fn", "tn", "shadow_errors", "shadow_pixels")


def frame_confusion(frame: int, mask: np.ndarray, labels: np.ndarray, roi: np.ndarray | None,
                    where: str) -> tuple[int, ...]:
    """One row of the per-frame confusion table (:data:`PIXEL_COLUMNS`): ``mask`` against ``labels`` in ``roi``."""
    fg = _foreground(mask, where)
    return ScoredLabels.of(labels, roi, (fg.shape[1], fg.shape[0]), where).confusion(frame, mask, where)


def confusion_of_frames(pixels: pd.DataFrame, start: int, stop: int) -> PixelConfusion:
    """The confusion summed over the rows of a per-frame table with ``start <= frame < stop``."""
    rows = pixels[(pixels["frame"] >= start) & (pixels["frame"] < stop)]
    return PixelConfusion(frames=len(rows), **{c: int(rows[c].sum()) for c in PIXEL_COLUMNS[1:]})
