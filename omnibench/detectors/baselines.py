"""Baseline detectors: OpenCV's subtractors and frame differencing on the shared back end.

The GMM variants of ``docs/gmm.md`` and OpenCV's other subtractors. Each baseline uses the same front end
(gamma, ERP) and back end (erode/dilate, ``C_p > T_h``, boxes, seam merge) as the
paper's detector, so the comparison isolates the foreground model. Factory defaults
are OpenCV's own unless stated.
"""

from __future__ import annotations

from typing import Annotated, Any

import cv2
import numpy as np
from pydantic import Field

from omnibench import registry
from omnibench.clips.model import ClipInfo
from omnibench.detectors.pipeline import (
    PipelineDetector,
    with_common_parameters,
)
from omnibench.detectors.subtractor import SubtractorDetector

LearningRate = Annotated[float, Field(ge=0, le=1)] | None
History = Annotated[int, Field(ge=1)]
Ratio = Annotated[float, Field(gt=0, le=1)]


@registry.detectors.register("mog2")
@with_common_parameters
class Mog2Detector(SubtractorDetector):
    """OpenCV MOG2 (Zivkovic 2004/2006) with OpenCV's defaults, shadows counted as background.

    ``docs/gmm.md``. Unlike ``proposed`` (no shadow model, [P] Eq. 8), this baseline keeps
    OpenCV's default ``detectShadows=True`` and drops the shadow label (127) from the mask.

    Parameters
    ----------
    history : int
        Frames of history (automatic learning rate ``1 / min(2 n, history)``).
    var_threshold : float
        ``Tb``: squared Mahalanobis distance to a background component.
    detect_shadows : bool
        Label shadows (then removed from the foreground).
    learning_rate : float or None
        ``apply`` learning rate; None = automatic.
    """

    display_name = "MOG2 (OpenCV)"
    method_kind = "baseline"
    binarise_mask = True

    def __init__(
        self,
        *,
        history: History = 500,
        var_threshold: Annotated[float, Field(gt=0)] = 16.0,
        detect_shadows: bool = True,
        learning_rate: LearningRate = None,
        **common: Any,
    ) -> None:
        super().__init__(learning_rate=learning_rate, **common)
        self.history, self.var_threshold, self.detect_shadows = history, var_threshold, detect_shadows

    def create_subtractor(self):
        """``cv2.createBackgroundSubtractorMOG2(history, varThreshold, detectShadows)``."""
        return cv2.createBackgroundSubtractorMOG2(self.history, self.var_threshold, self.detect_shadows)


@registry.detectors.register("knn")
@with_common_parameters
class KnnDetector(SubtractorDetector):
    """OpenCV KNN background subtractor (Zivkovic & van der Heijden 2006), shadows counted as background.

    ``docs/reconstructions.md#gmm-background-model`` (``gmm=knn`` extra baseline; not a GMM).

    Parameters
    ----------
    history : int
        Frames of history.
    dist2_threshold : float
        Squared distance threshold to a sample.
    detect_shadows : bool
        Label shadows (then removed from the foreground).
    learning_rate : float or None
        ``apply`` learning rate; None = automatic.
    """

    display_name = "KNN (OpenCV)"
    method_kind = "baseline"
    binarise_mask = True

    def __init__(
        self,
        *,
        history: History = 500,
        dist2_threshold: Annotated[float, Field(gt=0)] = 400.0,
        detect_shadows: bool = True,
        learning_rate: LearningRate = None,
        **common: Any,
    ) -> None:
        super().__init__(learning_rate=learning_rate, **common)
        self.history, self.dist2_threshold, self.detect_shadows = history, dist2_threshold, detect_shadows

    def create_subtractor(self):
        """``cv2.createBackgroundSubtractorKNN(history, dist2Threshold, detectShadows)``."""
        return cv2.createBackgroundSubtractorKNN(self.history, self.dist2_threshold, self.detect_shadows)


@registry.detectors.register("mog")
@with_common_parameters
class BgsegmMogDetector(SubtractorDetector):
    """OpenCV bgsegm MOG (KaewTraKulPong & Bowden 2001) with OpenCV's defaults.

    ``docs/gmm.md``: diagonal covariance, fixed 2.5² match threshold, no shadow detection.

    Parameters
    ----------
    history : int
        KB window length ``L`` (automatic rate ``1 / min(n, history)``).
    n_mixtures : int
        Gaussians per pixel.
    background_ratio : float
        Cumulative weight of the background components.
    noise_sigma : float
        Variance floor (and initial variance) as a standard deviation; 0 = automatic (15).
    learning_rate : float or None
        ``apply`` learning rate; None = automatic.
    """

    display_name = "MOG (OpenCV bgsegm, KB2001)"
    method_kind = "baseline"

    def __init__(
        self,
        *,
        history: History = 200,
        n_mixtures: Annotated[int, Field(ge=1, le=8)] = 5,
        background_ratio: Ratio = 0.7,
        noise_sigma: Annotated[float, Field(ge=0)] = 0.0,
        learning_rate: LearningRate = None,
        **common: Any,
    ) -> None:
        super().__init__(learning_rate=learning_rate, **common)
        self.history, self.n_mixtures = history, n_mixtures
        self.background_ratio, self.noise_sigma = background_ratio, noise_sigma

    def create_subtractor(self):
        """``cv2.bgsegm.createBackgroundSubtractorMOG(history, nmixtures, backgroundRatio, noiseSigma)``."""
        return cv2.bgsegm.createBackgroundSubtractorMOG(self.history, self.n_mixtures, self.background_ratio,
                                                        self.noise_sigma)


@registry.detectors.register("gmg")
@with_common_parameters
class GmgDetector(SubtractorDetector):
    """OpenCV bgsegm GMG (Godbehere, Matsukawa, Goldberg 2012) with OpenCV's defaults.

    The first ``initialization_frames`` frames only train the model (empty mask).

    Parameters
    ----------
    initialization_frames : int
        Frames used to initialise the background model.
    decision_threshold : float
        Posterior foreground probability above which a pixel is foreground.
    learning_rate : float or None
        ``apply`` learning rate; None = automatic.
    """

    display_name = "GMG (OpenCV bgsegm)"
    method_kind = "baseline"

    def __init__(
        self,
        *,
        initialization_frames: Annotated[int, Field(ge=1)] = 120,
        decision_threshold: Annotated[float, Field(gt=0, lt=1)] = 0.8,
        learning_rate: LearningRate = None,
        **common: Any,
    ) -> None:
        super().__init__(learning_rate=learning_rate, **common)
        self.initialization_frames, self.decision_threshold = initialization_frames, decision_threshold

    def create_subtractor(self):
        """``cv2.bgsegm.createBackgroundSubtractorGMG(initializationFrames, decisionThreshold)``."""
        return cv2.bgsegm.createBackgroundSubtractorGMG(self.initialization_frames, self.decision_threshold)


@registry.detectors.register("cnt")
@with_common_parameters
class CntDetector(SubtractorDetector):
    """OpenCV bgsegm CNT (Zeevi 2016): pixel-stability counting, single-threaded for determinism.

    Parameters
    ----------
    min_pixel_stability : int
        Frames of unchanged colour after which a pixel is background.
    use_history : bool
        Give long-stable pixels extra credit.
    max_pixel_stability : int
        Maximum credit of a pixel.
    learning_rate : float or None
        ``apply`` learning rate; None = automatic.
    """

    display_name = "CNT (OpenCV bgsegm)"
    method_kind = "baseline"

    def __init__(
        self,
        *,
        min_pixel_stability: Annotated[int, Field(ge=1)] = 15,
        use_history: bool = True,
        max_pixel_stability: Annotated[int, Field(ge=1)] = 15 * 60,
        learning_rate: LearningRate = None,
        **common: Any,
    ) -> None:
        super().__init__(learning_rate=learning_rate, **common)
        self.min_pixel_stability, self.use_history = min_pixel_stability, use_history
        self.max_pixel_stability = max_pixel_stability

    def create_subtractor(self):
        """``cv2.bgsegm.createBackgroundSubtractorCNT(..., isParallel=False)``."""
        return cv2.bgsegm.createBackgroundSubtractorCNT(self.min_pixel_stability, self.use_history,
                                                        self.max_pixel_stability, False)


@registry.detectors.register("gsoc")
@with_common_parameters
class GsocDetector(SubtractorDetector):
    """OpenCV bgsegm GSOC (sample-based, Google Summer of Code 2017) without motion compensation.

    Runs on one thread: its parallel loop draws from per-thread RNGs, so with several
    threads two runs on the same frames differ.

    Parameters
    ----------
    n_samples : int
        Samples kept per pixel.
    replace_rate : float
        Probability of replacing an old sample.
    propagation_rate : float
        Probability of propagating a sample to a neighbour.
    hits_threshold : int
        Hits a sample needs before it may be replaced.
    learning_rate : float or None
        ``apply`` learning rate; None = automatic.
    """

    display_name = "GSOC (OpenCV bgsegm)"
    method_kind = "baseline"
    single_threaded = True

    def __init__(
        self,
        *,
        n_samples: Annotated[int, Field(ge=1)] = 20,
        replace_rate: Ratio = 0.003,
        propagation_rate: Ratio = 0.01,
        hits_threshold: Annotated[int, Field(ge=1)] = 32,
        learning_rate: LearningRate = None,
        **common: Any,
    ) -> None:
        super().__init__(learning_rate=learning_rate, **common)
        self.n_samples, self.replace_rate = n_samples, replace_rate
        self.propagation_rate, self.hits_threshold = propagation_rate, hits_threshold

    def create_subtractor(self):
        """``cv2.bgsegm.createBackgroundSubtractorGSOC(mc=NONE, ...)``."""
        return cv2.bgsegm.createBackgroundSubtractorGSOC(
            mc=cv2.bgsegm.LSBP_CAMERA_MOTION_COMPENSATION_NONE, nSamples=self.n_samples,
            replaceRate=self.replace_rate, propagationRate=self.propagation_rate,
            hitsThreshold=self.hits_threshold)


@registry.detectors.register("lsbp")
@with_common_parameters
class LsbpDetector(SubtractorDetector):
    """OpenCV bgsegm LSBP (Guo et al. 2016, local SVD binary patterns) without motion compensation.

    Runs on one thread (per-thread RNGs, as GSOC).

    Parameters
    ----------
    n_samples : int
        Samples kept per pixel.
    lsbp_radius : int
        Radius of the LSBP descriptor.
    lsbp_threshold : int
        Threshold on the LSBP binary-string distance.
    min_count : int
        Matching samples needed for a pixel to be background.
    learning_rate : float or None
        ``apply`` learning rate; None = automatic.
    """

    display_name = "LSBP (OpenCV bgsegm)"
    method_kind = "baseline"
    single_threaded = True

    def __init__(
        self,
        *,
        n_samples: Annotated[int, Field(ge=1)] = 20,
        lsbp_radius: Annotated[int, Field(ge=1)] = 16,
        lsbp_threshold: Annotated[int, Field(ge=0)] = 8,
        min_count: Annotated[int, Field(ge=1)] = 2,
        learning_rate: LearningRate = None,
        **common: Any,
    ) -> None:
        super().__init__(learning_rate=learning_rate, **common)
        self.n_samples, self.lsbp_radius = n_samples, lsbp_radius
        self.lsbp_threshold, self.min_count = lsbp_threshold, min_count

    def create_subtractor(self):
        """``cv2.bgsegm.createBackgroundSubtractorLSBP(mc=NONE, nSamples, LSBPRadius, ...)``."""
        return cv2.bgsegm.createBackgroundSubtractorLSBP(
            mc=cv2.bgsegm.LSBP_CAMERA_MOTION_COMPENSATION_NONE, nSamples=self.n_samples,
            LSBPRadius=self.lsbp_radius, LSBPthreshold=self.lsbp_threshold, minCount=self.min_count)


@registry.detectors.register("frame_difference")
@with_common_parameters
class FrameDifferenceDetector(PipelineDetector):
    """Two-frame differencing: ``|G_t - G_{t-1}| > threshold`` on the grayscale image.

    The simplest temporal baseline (``docs/reconstructions.md#comparison-methods`` notation ``bin(|G_t - G_{t-1}|, T)``); the
    first frame of a clip has an empty mask.

    Parameters
    ----------
    threshold : int
        Gray-level difference above which a pixel is foreground.
    """

    display_name = "Frame difference"
    method_kind = "baseline"

    def __init__(
        self,
        *,
        threshold: Annotated[int, Field(ge=0, le=254)] = 25,
        **common: Any,
    ) -> None:
        super().__init__(**common)
        self.threshold = threshold
        self._previous: np.ndarray | None = None

    def start(self, info: ClipInfo) -> None:
        """Forget the previous frame."""
        self._previous = None

    def foreground(self, image: np.ndarray, frame_index: int) -> tuple[np.ndarray, int]:
        """Threshold the absolute difference to the previous frame."""
        gray = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
        previous, self._previous = self._previous, gray
        if previous is None:
            return np.zeros_like(gray), frame_index
        _, mask = cv2.threshold(cv2.absdiff(gray, previous), self.threshold, 255, cv2.THRESH_BINARY)
        return mask, frame_index
