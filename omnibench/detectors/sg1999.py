"""A vectorised Stauffer–Grimson (1999) per-pixel Gaussian mixture background model.

[P] ref. [25]; ``docs/reconstructions.md#stauffer-grimson-gmm``. OpenCV 5 has no pure SG model, so this is
our own implementation on whole-image numpy arrays of shape ``(H, W, K)``. Per pixel,
K Gaussians with weight ``w``, mean ``mu`` (one value per channel) and one isotropic
variance ``var`` (``Sigma = var I``, [P] Eq. 7). For a new value ``X``:

* component k *matches* if ``|X - mu_k|^2 < var_threshold * var_k`` (SG: 2.5 sigma,
  ``var_threshold = 6.25``); the match with the largest ``w / sigma`` wins;
* ``w <- (1 - a) w + a M`` and, for the match, ``mu <- mu + r (X - mu)``,
  ``var <- var + r (|X - mu|^2 - var)`` with ``r = a / w`` (the common practical
  replacement of SG's ``a * eta(X)``, ``docs/reconstructions.md#stauffer-grimson-gmm``; RECON);
* without a match, the least probable component becomes ``(X, var_init, w_init)``;
* components sorted by ``w / sigma``; the first ones whose cumulative weight reaches
  ``background_ratio`` (SG's T) are background; ``X`` is foreground unless it matched one.

RECON choices (documented, not in SG 1999): the first frame initialises component 0
with weight 1; the automatic learning rate is ``1 / min(n, history)`` (the KB-style
window, so the model converges within the first frames); ``var_init = 900``
(``(2 * 15)^2`` as in OpenCV's bgsegm MOG) and a variance floor ``var_min = 16``.
"""

from __future__ import annotations

import numpy as np

#: Variance of a new component (RECON, OpenCV bgsegm MOG's value).
VAR_INIT = 900.0
#: Variance floor (RECON).
VAR_MIN = 16.0
#: Weight of a new component (RECON).
WEIGHT_INIT = 0.05


class StaufferGrimsonModel:
    """Per-pixel mixture of ``n_mixtures`` isotropic Gaussians (see the module docstring).

    State arrays put the component first (``weight[k]`` and ``var[k]`` are ``H x W``,
    ``mean[k]`` is ``C x H x W``) so that every step is a whole-image operation on
    contiguous planes, looped over the K (<= 8) components only.

    Parameters
    ----------
    n_mixtures : int
        K, Gaussians per pixel.
    history : int
        Window of the automatic learning rate ``1 / min(n, history)``.
    var_threshold : float
        Squared-distance match threshold in units of the variance (6.25 = 2.5 sigma).
    background_ratio : float
        SG's ``T``: cumulative weight of the background components.
    learning_rate : float or None
        Fixed ``a``; None = automatic.
    """

    def __init__(self, n_mixtures: int = 5, history: int = 500, var_threshold: float = 6.25,
                 background_ratio: float = 0.7, learning_rate: float | None = None) -> None:
        self.k = n_mixtures
        self.history = history
        self.var_threshold = np.float32(var_threshold)
        self.background_ratio = np.float32(background_ratio)
        self.learning_rate = learning_rate
        self.frames = 0
        self.weight: np.ndarray | None = None
        self.mean: np.ndarray | None = None
        self.var: np.ndarray | None = None

    def apply(self, image: np.ndarray) -> np.ndarray:
        """Classify one ``uint8`` image (``H x W`` or ``H x W x C``) and update the model.

        Returns
        -------
        ndarray
            ``uint8`` mask, 255 = foreground.
        """
        x = image.astype(np.float32)
        x = x[None] if x.ndim == 2 else np.ascontiguousarray(np.moveaxis(x, 2, 0))   # C x H x W
        if self.weight is None or self.mean.shape[1:] != x.shape:
            self._initialise(x)
            return np.zeros(x.shape[1:], np.uint8)
        self.frames += 1
        alpha = self.learning_rate if self.learning_rate is not None else 1.0 / min(self.frames + 1, self.history)
        return self._step(x, np.float32(alpha))

    def _initialise(self, x: np.ndarray) -> None:
        channels, h, w = x.shape
        self.frames = 0
        self.weight = np.zeros((self.k, h, w), np.float32)
        self.weight[0] = 1.0
        self.mean = np.zeros((self.k, channels, h, w), np.float32)
        self.mean[0] = x
        self.var = np.full((self.k, h, w), VAR_INIT, np.float32)
        # Work buffers, allocated once: fresh large arrays every frame cost page faults.
        self._diff = np.empty_like(self.mean)
        self._dist2 = np.empty_like(self.var)
        self._square = np.empty_like(self.var)

    def _step(self, x: np.ndarray, alpha: np.float32) -> np.ndarray:
        weight, mean, var = self.weight, self.mean, self.var
        diff = np.subtract(x[None], mean, out=self._diff)      # K x C x H x W
        dist2 = np.square(diff[:, 0], out=self._dist2)         # squared distance per component
        for c in range(1, diff.shape[1]):
            dist2 += np.square(diff[:, c], out=self._square)
        fitness = weight / np.sqrt(var)                        # SG's w / sigma
        matches = (dist2 < self.var_threshold * var) & (weight > 0)
        # The matching component of largest fitness owns the pixel.
        best = np.full(x.shape[1:], -1, np.int8)
        best_fitness = np.full(x.shape[1:], -1.0, np.float32)
        for k in range(self.k):
            better = matches[k] & (fitness[k] > best_fitness)
            np.copyto(best, np.int8(k), where=better)
            np.copyto(best_fitness, fitness[k], where=better)
        matched = best >= 0
        # Background iff the weight of the fitter components is below T (SG's B rule).
        fitter_weight = np.zeros_like(best_fitness)
        for k in range(self.k):
            np.add(fitter_weight, weight[k], out=fitter_weight, where=fitness[k] > best_fitness)
        is_background = matched & (fitter_weight < self.background_ratio)

        for k in range(self.k):
            owner = best == k
            weight[k] *= np.float32(1) - alpha
            np.add(weight[k], alpha, out=weight[k], where=owner)
            rho = np.zeros_like(best_fitness)
            np.divide(alpha, weight[k], out=rho, where=owner)   # owners have weight >= alpha > 0
            np.minimum(rho, np.float32(1), out=rho)
            mean[k] += np.multiply(diff[k], rho[None], out=diff[k])
            var[k] += rho * (dist2[k] - var[k])
        np.maximum(var, VAR_MIN, out=var)
        self._replace_least_probable(x, ~matched, fitness)
        weight /= weight.sum(axis=0, keepdims=True)
        return np.where(is_background, np.uint8(0), np.uint8(255))

    def _replace_least_probable(self, x: np.ndarray, unmatched: np.ndarray, fitness: np.ndarray) -> None:
        if not unmatched.any():
            return
        rows, cols = np.nonzero(unmatched)
        worst = np.argmin(np.where(self.weight[:, rows, cols] > 0, fitness[:, rows, cols], -1.0), axis=0)
        self.weight[worst, rows, cols] = WEIGHT_INIT
        self.mean[worst, :, rows, cols] = x[:, rows, cols].T
        self.var[worst, rows, cols] = VAR_INIT
