"""[S2]'s detector: ego-motion compensation (LK + bilinear model), then a per-pixel MoG.

``docs/reconstructions.md#s2-ego-motion``, variant ``per_pixel_mog`` (its default): the KB2001 model
(``cv2.bgsegm`` MOG, online EM in its first phase) learns the background of frames
*stabilised* to the clip's first frame, and its mask is mapped back to the current
frame. [S2]'s SVM and Kalman stages are not part of detection and are not used here.
"""

from __future__ import annotations

from typing import Annotated, Any

import cv2
import numpy as np
from pydantic import Field

from omnibench import registry
from omnibench.clips.model import ClipInfo
from omnibench.detectors.egomotion import apply_bilinear, fit_bilinear, track_features
from omnibench.detectors.pipeline import (
    PipelineDetector,
    with_common_parameters,
)
from omnibench.detectors.temporal import to_gray


@registry.detectors.register("s2_egomotion_mog")
@with_common_parameters
class S2EgomotionMogDetector(PipelineDetector):
    """[S2] detector: LK + bilinear ego-motion, frames stabilised to the first, KB2001 MoG (reconstructed).

    ``docs/reconstructions.md#s2-ego-motion``–5. Per frame: features of ``G_{t-1}`` tracked into ``G_t``
    (:func:`~omnibench.detectors.egomotion.track_features`), forward model ``F_t``
    (t-1 -> t) and inverse model ``T_t`` (t -> t-1) fitted with the [S2] inlier loop;
    the sampling grid from the first frame to frame t is composed as ``S_t = F_t(S_{t-1})``
    (exact, the polynomial evaluated on the grid) and its inverse as
    ``Q_t = Q_{t-1}(T_t)`` (resampled); MoG runs on ``G_t`` sampled at ``S_t`` and its mask
    is brought back with ``Q_t`` (ERP grids wrap at the seam; other images replicate
    their border). On a still camera both grids stay the identity
    and this is bgsegm MOG on grayscale frames.

    Parameters
    ----------
    max_corners : int
        Features tracked per frame.
    quality_level : float
        ``goodFeaturesToTrack`` quality level (the OpenCV sample uses 0.3 on real
        video; 0.01 finds features on low-texture scenes).
    inlier_px : float
        Inlier radius of the model refit (RECON).
    history : int
        KB window ``L`` of the MoG.
    n_mixtures : int
        Gaussians per pixel.
    background_ratio : float
        Cumulative weight of the background components.
    noise_sigma : float
        MoG variance floor as a standard deviation (0 = OpenCV's automatic 15).
    """

    display_name = "S2 ego-motion + MoG (reconstructed)"
    method_kind = "reconstruction"

    def __init__(
        self,
        *,
        max_corners: Annotated[int, Field(ge=8)] = 500,
        quality_level: Annotated[float, Field(gt=0, lt=1)] = 0.01,
        inlier_px: Annotated[float, Field(gt=0)] = 1.0,
        history: Annotated[int, Field(ge=1)] = 200,
        n_mixtures: Annotated[int, Field(ge=1, le=8)] = 5,
        background_ratio: Annotated[float, Field(gt=0, le=1)] = 0.7,
        noise_sigma: Annotated[float, Field(ge=0)] = 0.0,
        **common: Any,
    ) -> None:
        super().__init__(**common)
        self.max_corners, self.quality_level, self.inlier_px = max_corners, quality_level, inlier_px
        self.history, self.n_mixtures = history, n_mixtures
        self.background_ratio, self.noise_sigma = background_ratio, noise_sigma
        self._previous: np.ndarray | None = None
        self._to_current: tuple[np.ndarray, np.ndarray] | None = None     # S_t: first-frame grid -> frame t
        self._to_first: tuple[np.ndarray, np.ndarray] | None = None       # Q_t - identity (displacement)
        self._grid: tuple[np.ndarray, np.ndarray] | None = None
        self._border = cv2.BORDER_REPLICATE
        self._mog = None

    def start(self, info: ClipInfo) -> None:
        """Forget the previous frame, the stabilisation grids and the MoG."""
        self._previous = self._to_current = self._to_first = self._grid = None
        self._border = cv2.BORDER_WRAP if info.periodic else cv2.BORDER_REPLICATE
        self._mog = cv2.bgsegm.createBackgroundSubtractorMOG(self.history, self.n_mixtures,
                                                             self.background_ratio, self.noise_sigma)

    def foreground(self, image: np.ndarray, frame_index: int) -> tuple[np.ndarray, int]:
        """MoG mask of the stabilised frame, mapped back to frame ``t``."""
        gray = to_gray(image)
        previous, self._previous = self._previous, gray
        if previous is None:
            height, width = gray.shape
            self._grid = tuple(np.meshgrid(np.arange(width, dtype=np.float32), np.arange(height, dtype=np.float32)))
            self._to_current = (self._grid[0].copy(), self._grid[1].copy())
            self._to_first = (np.zeros_like(self._grid[0]), np.zeros_like(self._grid[1]))
            return self._mog.apply(gray), frame_index
        p_previous, p_current = track_features(previous, gray, self.max_corners, self.quality_level)
        forward, _ = fit_bilinear(p_previous, p_current, self.inlier_px)
        inverse, _ = fit_bilinear(p_current, p_previous, self.inlier_px)
        sx, sy = apply_bilinear(forward, *self._to_current)
        self._to_current = (sx.astype(np.float32), sy.astype(np.float32))
        # Q_t(x) = Q_{t-1}(T_t(x)), kept as a displacement so that it is continuous across the seam.
        grid_x, grid_y = self._grid
        tx, ty = (a.astype(np.float32) for a in apply_bilinear(inverse, grid_x, grid_y))
        dx, dy = self._to_first
        self._to_first = (cv2.remap(dx, tx, ty, cv2.INTER_LINEAR, borderMode=self._border) + (tx - grid_x),
                          cv2.remap(dy, tx, ty, cv2.INTER_LINEAR, borderMode=self._border) + (ty - grid_y))
        stabilised = cv2.remap(gray, *self._to_current, cv2.INTER_LINEAR, borderMode=self._border)
        mask_first = self._mog.apply(stabilised)
        mask = cv2.remap(mask_first, grid_x + self._to_first[0], grid_y + self._to_first[1], cv2.INTER_NEAREST,
                         borderMode=self._border)
        return mask, frame_index
