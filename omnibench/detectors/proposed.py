"""The proposed detector of [P]: gamma + ERP front end, GMM background, erode/dilate, contours.

[P] Fig. 6, Secs. II-B..III-C; what [P] leaves open is in ``docs/reconstructions.md#front-end``
and ``#the-proposed-detector``. The GMM is a parameter:

* ``fast`` (default): Zivkovic's GMM ([P] refs [46], [47]) compiled with numba,
  :class:`~omnibench.detectors.zivkovic.ZivkovicGMM` (``docs/gmm.md``): OpenCV MOG2's update, order
  of operations and float32 arithmetic, hence OpenCV's masks, on one thread;
* ``zivkovic``: OpenCV MOG2 itself, the isotropic ``sigma^2 I`` of [P] Eq. 7;
  ``cv2.createBackgroundSubtractorMOG2(history, Tb, detectShadows)`` and
  ``setNMixtures(K)``, ``setBackgroundRatio(TB)``;
* ``kb2001``: OpenCV bgsegm MOG ([P] ref. [24]; diagonal covariance, fixed 2.5² match);
* ``sg1999``: our vectorised Stauffer–Grimson ([P] ref. [25]),
  :class:`~omnibench.detectors.sg1999.StaufferGrimsonModel`.

``fast`` follows OpenCV where OpenCV departs from the papers (its variance clamps
``[4, 75]``, its shadow test, its in-loop pruning; see :mod:`omnibench.detectors.zivkovic_kernel`).
It is the default (why: ``docs/gmm.md``): its masks equal MOG2's
on every pixel of every frame of the sunny and cloudy scenes and of CDnet highway, and the
main job's metrics are identical. On one core the GMM costs 0.24-0.26x MOG2's time per frame
on the detector benchmark's frames (0.36-0.39x on the sunny scene, where more pixels hold
several modes), and the whole detector 0.41-0.44x the stock OpenCV composition, with the
front end's remap compiled (:class:`omnibench.camera.bilinear.FixedPointRemap`, the bytes of
``cv2.remap``; ``docs/gmm.md``).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

import cv2
import numpy as np
from pydantic import Field

from omnibench import registry
from omnibench.clips.model import ClipInfo
from omnibench.detectors.pipeline import (
    PipelineDetector,
    with_common_parameters,
)
from omnibench.detectors.sg1999 import StaufferGrimsonModel
from omnibench.detectors.zivkovic import ZivkovicGMM
from omnibench.errors import OmnibenchError

GmmVariant = Literal["fast", "zivkovic", "kb2001", "sg1999"]

#: Per-variant defaults of history, Tb and TB (``docs/reconstructions.md#gmm-background-model``; sg1999 values RECON).
VARIANT_DEFAULTS: dict[str, dict[str, float]] = {
    "zivkovic": {"history": 500, "var_threshold": 16.0, "background_ratio": 0.9},
    "fast": {"history": 500, "var_threshold": 16.0, "background_ratio": 0.9},
    "kb2001": {"history": 200, "var_threshold": 6.25, "background_ratio": 0.7},
    "sg1999": {"history": 500, "var_threshold": 6.25, "background_ratio": 0.7},
}


@registry.detectors.register("proposed")
@with_common_parameters
class ProposedDetector(PipelineDetector):
    """The paper's detector: gamma + ERP, a per-pixel GMM, erode/dilate ``m``, ``C_p > T_h`` ([P] Sec. III).

    [P] Eq. 8's threshold ``th`` has two readings (``docs/reconstructions.md#gmm-background-model``): the
    distance threshold ``Tb`` (``var_threshold``) or the background weight ``TB``
    (``background_ratio``); both are exposed. The mask is strictly binary (Eq. 8): with
    ``detect_shadows`` the shadow label is dropped from the foreground.

    Parameters
    ----------
    gmm : {"fast", "zivkovic", "kb2001", "sg1999"}
        Background model: our compiled MOG2 (OpenCV's masks), OpenCV MOG2, OpenCV bgsegm
        MOG, or our Stauffer–Grimson.
    n_mixtures : int
        K, Gaussians per pixel ([P]: 3 to 5).
    history : int or None
        History / window length; None = the variant's default (500, 500, 200, 500 in the
        order above).
    var_threshold : float or None
        ``Tb``: squared distance to a component in units of its variance (MOG2 16,
        SG 6.25 = 2.5 sigma); None = the variant's default. Fixed at 6.25 in kb2001.
    background_ratio : float or None
        ``TB``: cumulative weight of the background components; None = the variant's
        default (0.9, 0.9, 0.7, 0.7).
    noise_sigma : float
        kb2001 only: variance floor as a standard deviation (0 = OpenCV's automatic 15).
    detect_shadows : bool
        zivkovic and fast only: MOG2 shadow detection (shadows then count as background).
    shadow_threshold : float
        zivkovic and fast only: MOG2 ``tau``, darkest shadow relative to the background.
    learning_rate : float or None
        Fixed learning rate; None = automatic (MOG2 ``1/min(2n, history)``, KB and SG
        ``1/min(n, history)``).
    """

    display_name = "Proposed (GMM, Premachandra 2020)"
    method_kind = "paper"

    def __init__(
        self,
        *,
        gmm: GmmVariant = "fast",
        n_mixtures: Annotated[int, Field(ge=1, le=8)] = 5,
        history: Annotated[int, Field(ge=1)] | None = None,
        var_threshold: Annotated[float, Field(gt=0)] | None = None,
        background_ratio: Annotated[float, Field(gt=0, le=1)] | None = None,
        noise_sigma: Annotated[float, Field(ge=0)] = 0.0,
        detect_shadows: bool = False,
        shadow_threshold: Annotated[float, Field(gt=0, lt=1)] = 0.5,
        learning_rate: Annotated[float, Field(ge=0, le=1)] | None = None,
        **common: Any,
    ) -> None:
        super().__init__(**common)
        defaults = VARIANT_DEFAULTS[gmm]
        if gmm == "kb2001" and var_threshold not in (None, 6.25):
            raise OmnibenchError("var_threshold", "kb2001 (OpenCV bgsegm MOG) has a fixed 2.5^2 match threshold")
        if detect_shadows and gmm not in ("zivkovic", "fast"):
            raise OmnibenchError("detect_shadows", f"only the zivkovic GMM models shadows, not {gmm}")
        self.gmm = gmm
        self.n_mixtures = n_mixtures
        self.history = int(history if history is not None else defaults["history"])
        self.var_threshold = float(var_threshold if var_threshold is not None else defaults["var_threshold"])
        self.background_ratio = float(background_ratio if background_ratio is not None
                                      else defaults["background_ratio"])
        self.noise_sigma = noise_sigma
        self.detect_shadows = detect_shadows
        self.shadow_threshold = shadow_threshold
        self.learning_rate = learning_rate
        self.binarise_mask = detect_shadows
        self._model = None

    def start(self, info: ClipInfo) -> None:
        """Create a fresh background model of the chosen variant."""
        self._model = self._create_model()

    def _create_model(self):
        if self.gmm == "zivkovic":
            model = cv2.createBackgroundSubtractorMOG2(self.history, self.var_threshold, self.detect_shadows)
            model.setNMixtures(self.n_mixtures)
            model.setBackgroundRatio(self.background_ratio)
            model.setShadowThreshold(self.shadow_threshold)
            return model
        if self.gmm == "fast":
            return ZivkovicGMM(self.history, self.var_threshold, self.detect_shadows, n_mixtures=self.n_mixtures,
                               background_ratio=self.background_ratio, shadow_threshold=self.shadow_threshold)
        if self.gmm == "kb2001":
            return cv2.bgsegm.createBackgroundSubtractorMOG(self.history, self.n_mixtures, self.background_ratio,
                                                            self.noise_sigma)
        return StaufferGrimsonModel(self.n_mixtures, self.history, self.var_threshold, self.background_ratio,
                                    self.learning_rate)

    def foreground(self, image: np.ndarray, frame_index: int) -> tuple[np.ndarray, int]:
        """The GMM's foreground mask of this frame ([P] Eq. 8)."""
        if self.gmm == "sg1999":
            return self._model.apply(image), frame_index
        rate = -1.0 if self.learning_rate is None else self.learning_rate
        if self.gmm == "fast":
            return self._model.apply(image, rate), frame_index
        return self._model.apply(image, learningRate=rate), frame_index
