"""Zivkovic's adaptive GMM on the compiled kernel: a drop-in for OpenCV's MOG2 ``apply``.

[P] refs [46], [47]; ``docs/gmm.md``. :class:`ZivkovicGMM` holds the per-pixel
state and the frame counter and runs :func:`omnibench.detectors.zivkovic_kernel.update`
once per frame with OpenCV's parameters and learning-rate schedule, so that
``ZivkovicGMM(...).apply(image, rate)`` returns the mask of
``cv2.createBackgroundSubtractorMOG2(...).apply(image, learningRate=rate)``
(``tests/detectors/test_detectors_zivkovic.py``).
"""

from __future__ import annotations

import numpy as np

from omnibench.errors import OmnibenchError

_F32 = np.float32

#: OpenCV MOG2's constants that the harness does not expose (``docs/gmm.md``, source defaults).
VAR_THRESHOLD_GEN = 9.0
VAR_INIT = 15.0
VAR_MIN = 4.0
VAR_MAX = 75.0
COMPLEXITY_REDUCTION = 0.05
SHADOW_VALUE = 127


class ZivkovicGMM:
    """Per-pixel adaptive mixture of ``n_mixtures`` isotropic Gaussians (OpenCV MOG2 semantics).

    Parameters
    ----------
    history : int
        Length of the history: the automatic learning rate is ``1 / min(2 n, history)``
        at the ``n``-th frame since the (re)start.
    var_threshold : float
        ``Tb``: squared distance, in units of a mode's variance, under which a sample is
        explained by a background mode.
    detect_shadows : bool
        Label shadows ``shadow_value`` instead of foreground (Prati et al. 2003 test).
    n_mixtures : int
        ``K``, at most this many modes per pixel (1..255).
    background_ratio : float
        ``TB = 1 - c_f``: cumulative weight of the modes that make the background.
    shadow_threshold : float
        ``tau``: darkest shadow relative to the background.
    var_threshold_gen, var_init, var_min, var_max, complexity_reduction : float
        ``Tg``, initial variance, variance clamps and ``c_T``; OpenCV's defaults.
    shadow_value : int
        Mask value of shadow pixels.
    """

    def __init__(
        self,
        history: int = 500,
        var_threshold: float = 16.0,
        detect_shadows: bool = False,
        *,
        n_mixtures: int = 5,
        background_ratio: float = 0.9,
        shadow_threshold: float = 0.5,
        var_threshold_gen: float = VAR_THRESHOLD_GEN,
        var_init: float = VAR_INIT,
        var_min: float = VAR_MIN,
        var_max: float = VAR_MAX,
        complexity_reduction: float = COMPLEXITY_REDUCTION,
        shadow_value: int = SHADOW_VALUE,
    ) -> None:
        if not 1 <= n_mixtures <= 255:
            raise OmnibenchError("n_mixtures", f"must be in 1..255 (got {n_mixtures})")
        self.history = int(history)
        self.var_threshold = float(var_threshold)
        self.detect_shadows = bool(detect_shadows)
        self.n_mixtures = int(n_mixtures)
        self.background_ratio = float(background_ratio)
        self.shadow_threshold = float(shadow_threshold)
        self.var_threshold_gen = float(var_threshold_gen)
        self.var_init = float(var_init)
        self.var_min, self.var_max = sorted((float(var_min), float(var_max)))
        self.complexity_reduction = float(complexity_reduction)
        self.shadow_value = int(shadow_value)
        self.nframes = 0
        self._shape: tuple[int, ...] | None = None
        self._dtype: np.dtype | None = None

    def _initialise(self, image: np.ndarray) -> None:
        """Empty model for images of this shape and type (OpenCV: all-zero state, no modes)."""
        height, width = image.shape[:2]
        channels = 1 if image.ndim == 2 else image.shape[2]
        pixels = height * width
        self._shape, self._dtype = image.shape, image.dtype
        self.weight = np.zeros((self.n_mixtures, pixels), _F32)
        self.variance = np.zeros((self.n_mixtures, pixels), _F32)
        self.mean = np.zeros((self.n_mixtures, channels, pixels), _F32)
        self.used = np.zeros(pixels, np.uint8)
        from omnibench.detectors.zivkovic_kernel import BLOCK  # numba, imported when a model is first built

        self._full = np.empty(BLOCK, np.uint8)
        self.nframes = 0

    def learning_rate(self, requested: float) -> float:
        """The learning rate OpenCV uses at the current frame.

        ``requested`` if it is ``>= 0`` and this is not the first frame, else
        ``1 / min(2 nframes, history)``.
        """
        if requested >= 0 and self.nframes > 1:
            return float(requested)
        return 1.0 / min(2 * self.nframes, self.history)

    def apply(self, image: np.ndarray, learning_rate: float = -1.0) -> np.ndarray:
        """Update the model with one frame and return its mask (0, 255, shadows ``shadow_value``).

        Parameters
        ----------
        image : ndarray
            ``(H, W)``, ``(H, W, 1)`` or ``(H, W, 3)`` uint8 or float32 (float values in
            [0, 255], used unscaled as by OpenCV).
        learning_rate : float
            Negative = automatic; 0 = no update; ``>= 1`` = restart from this frame.

        Returns
        -------
        ndarray
            ``(H, W)`` uint8 mask.
        """
        if image.dtype not in (np.uint8, np.float32):
            raise OmnibenchError("image", f"expected uint8 or float32 frames, got {image.dtype}")
        if not (image.ndim == 2 or (image.ndim == 3 and image.shape[2] in (1, 3))):
            raise OmnibenchError("image", f"expected a grey or 3-channel frame, got shape {image.shape}")
        if self.nframes == 0 or learning_rate >= 1 or image.shape != self._shape or image.dtype != self._dtype:
            self._initialise(image)
        self.nframes += 1
        alpha = self.learning_rate(learning_rate)
        samples = np.ascontiguousarray(image).reshape(-1)
        mask = np.empty(image.shape[:2], np.uint8)  # a new array per frame, as OpenCV's apply returns
        from omnibench.detectors.zivkovic_kernel import update

        update(samples, self.weight, self.variance, self.mean, self.used, mask.reshape(-1), self._full,
               _F32(alpha), _F32(-alpha * float(_F32(self.complexity_reduction))), _F32(self.var_threshold),
               _F32(self.background_ratio), _F32(self.var_threshold_gen), _F32(self.var_init),
               _F32(self.var_min), _F32(self.var_max), self.detect_shadows, _F32(self.shadow_threshold),
               np.uint8(self.shadow_value))
        return mask
