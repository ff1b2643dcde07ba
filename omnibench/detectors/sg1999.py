"""A vectorised Stauffer–Grimson (1999) per-pixel Gaussian mixture background model.

[P] ref. [25]; spec ``algorithms.md`` §3.1. OpenCV 5 has no pure SG model, so this is
our own implementation on whole-image numpy arrays of shape ``(H, W, K)``. Per pixel,
K Gaussians with weight ``w``, mean ``mu`` (one value per channel) and one isotropic
variance ``var`` (``Sigma = var I``, [P] Eq. 7). For a new value ``X``:

* component k *matches* if ``|X - mu_k|^2 < var_threshold * var_k`` (SG: 2.5 sigma,
  ``var_threshold = 6.25``); the match with the largest ``w / sigma`` wins;
* ``w <- (1 - a) w + a M`` and, for the match, ``mu <- mu + r (X - mu)``,
  ``var <- var + r (|X - mu|^2 - var)`` with ``r = a / w`` (the common practical
  replacement of SG's ``a * eta(X)``, spec §3.1; RECON);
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
        self.var_threshold = var_threshold
        self.background_ratio = background_ratio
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
        if x.ndim == 2:
            x = x[..., None]
        if self.weight is None or self.mean.shape[:2] != x.shape[:2] or self.mean.shape[3] != x.shape[2]:
            self._initialise(x)
            return np.zeros(x.shape[:2], np.uint8)
        self.frames += 1
        alpha = self.learning_rate if self.learning_rate is not None else 1.0 / min(self.frames + 1, self.history)
        return self._step(x, np.float32(alpha))

    def _initialise(self, x: np.ndarray) -> None:
        h, w, c = x.shape
        self.frames = 0
        self.weight = np.zeros((h, w, self.k), np.float32)
        self.weight[..., 0] = 1.0
        self.mean = np.zeros((h, w, self.k, c), np.float32)
        self.mean[..., 0, :] = x
        self.var = np.full((h, w, self.k), VAR_INIT, np.float32)

    def _step(self, x: np.ndarray, alpha: np.float32) -> np.ndarray:
        weight, mean, var = self.weight, self.mean, self.var
        diff = x[:, :, None, :] - mean                        # (H, W, K, C)
        dist2 = np.einsum("hwkc,hwkc->hwk", diff, diff)       # squared distance per component
        fitness = weight / np.sqrt(var)                       # SG's w / sigma
        matches = (dist2 < self.var_threshold * var) & (weight > 0)
        matched_any = matches.any(axis=2)
        best = np.argmax(np.where(matches, fitness, -1.0), axis=2)   # (H, W)
        background = self._background_components(weight, fitness)
        is_background = np.take_along_axis(background, best[..., None], axis=2)[..., 0] & matched_any

        # Weight update: w <- (1 - a) w + a M.
        owner = np.zeros_like(matches)
        np.put_along_axis(owner, best[..., None], matched_any[..., None], axis=2)
        weight *= 1.0 - alpha
        weight += alpha * owner
        # Matched component: mean and variance with r = a / w.
        rho = np.where(owner, np.minimum(alpha / np.maximum(weight, np.float32(1e-6)), 1.0), 0.0).astype(np.float32)
        mean += rho[..., None] * diff
        var += rho * (dist2 - var)
        np.maximum(var, VAR_MIN, out=var)
        # No match: replace the least probable component by a new one at X.
        self._replace_least_probable(x, ~matched_any, fitness)
        weight /= weight.sum(axis=2, keepdims=True)
        return np.where(is_background, np.uint8(0), np.uint8(255))

    def _background_components(self, weight: np.ndarray, fitness: np.ndarray) -> np.ndarray:
        """Boolean ``(H, W, K)``: component belongs to SG's background set B."""
        order = np.argsort(-fitness, axis=2, kind="stable")
        sorted_w = np.take_along_axis(weight, order, axis=2)
        cum_before = np.cumsum(sorted_w, axis=2) - sorted_w
        in_b_sorted = (cum_before < self.background_ratio) & (sorted_w > 0)
        in_b = np.empty_like(in_b_sorted)
        np.put_along_axis(in_b, order, in_b_sorted, axis=2)
        return in_b

    def _replace_least_probable(self, x: np.ndarray, unmatched: np.ndarray, fitness: np.ndarray) -> None:
        if not unmatched.any():
            return
        rows, cols = np.nonzero(unmatched)
        worst = np.argmin(np.where(self.weight > 0, fitness, -1.0)[rows, cols], axis=1)
        self.weight[rows, cols, worst] = WEIGHT_INIT
        self.mean[rows, cols, worst] = x[rows, cols]
        self.var[rows, cols, worst] = VAR_INIT
