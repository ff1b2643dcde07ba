"""Seeded Gaussian sensor noise of a synthetic clip: one noise bank per clip, one window offset per frame.

Drawing ``H·W·3`` normals per frame would cost more than rendering it; instead a clip
draws one noise image :data:`NOISE_PAD` pixels larger than the frame in each direction,
and frame ``k`` adds the window at an offset drawn from ``(seed, k)`` alone, so every pixel
gets a different noise sample in every frame and the noise of a frame does not depend on
which frames were rendered or read before it. The black border is noisy too, as on a
real sensor. The bank and the offsets go into the packed frame store with the noise-free
frames, and the reader adds them back (``docs/frames.md``).
"""

from __future__ import annotations

import numpy as np

from omnibench.clips.packed.noise import NoiseBank, NoiseOffset, SensorFrame

#: Extra rows and columns of the noise bank: the range of the per-frame window offsets.
NOISE_PAD = 97


class SensorNoise:
    """The sensor noise of one clip.

    Parameters
    ----------
    seed : int
        The clip's noise seed (drawn by the renderer from the rendering stream).
    sigma : float
        Standard deviation in 8-bit levels (``sensor.noise_sigma``); 0 = no noise.
    shape : tuple of int
        ``(H, W)`` of the frames.
    """

    def __init__(self, seed: int, sigma: float, shape: tuple[int, int]) -> None:
        self.seed, self.sigma, self.shape = int(seed), float(sigma), (int(shape[0]), int(shape[1]))
        self.bank: NoiseBank | None = None
        if self.sigma > 0:
            rng = np.random.default_rng(self.seed)
            signed_rgb = np.round(rng.normal(0.0, self.sigma, (self.shape[0] + NOISE_PAD,
                                                               self.shape[1] + NOISE_PAD, 3))).astype(np.int16)
            self.bank = NoiseBank.from_signed(signed_rgb[..., ::-1])  # drawn in RGB order, frames are BGR

    def offset(self, frame_index: int) -> NoiseOffset:
        """``(dy, dx)`` of the bank window of frame ``frame_index`` (``(0, 0)`` without noise)."""
        if self.bank is None:
            return (0, 0)
        rng = np.random.default_rng((self.seed, frame_index))
        return int(rng.integers(NOISE_PAD)), int(rng.integers(NOISE_PAD))

    def frame(self, clean: np.ndarray, frame_index: int) -> SensorFrame:
        """Frame ``frame_index`` at the sensor: the noise-free BGR image ``clean`` and its noise window."""
        return SensorFrame(clean, self.bank, self.offset(frame_index))
