"""Per-frame illumination change of the ground and lighting events (``docs/metrics.md``).

[P] Sec. III-A: outdoor light "slightly changes as sunlight changes. Sometimes it changes
sharply following the changes of cloud conditions", and the GMM is claimed robust to both.
To test the claim the renderer records, for every frame, how fast the light on the ground
is changing, and marks the frames inside a *lighting event*. The measure (RECON, [P]
gives none):

* ``L_k(p)``: luminance (Rec. 601 weights) of the lit, empty ground at pixel ``p`` of the
  ERP reference frame in frame ``k``: ``drift(t_k) · (A(p) + c(p, t_k) · S(p))``, the
  renderer's own model (ambient ``A``, direct sun ``S``, moving cloud factor ``c``, global
  drift), without actors, their cast shadows, rain streaks or sensor noise, because those
  are not illumination. ``p`` runs over :data:`SAMPLES` ground pixels picked evenly from
  all ground pixels of the reference frame (every ground pixel when there are fewer).
* ``light_change_k = mean_p |L_k(p) / L_{k-n}(p) - 1|`` with ``n`` =
  :data:`WINDOW_S` · fps frames (1 s; at least one frame; ``k - n`` clipped at 0). Per
  pixel rather than of the mean, so that a cloud shadow entering one side of the view
  while another leaves the other side counts.
* ``lighting_event_k = light_change_k >`` :data:`EVENT_THRESHOLD` = 0.02: a 2 % change
  within one second is 2-3 grey levels on a ground of 100-150, about the sensor noise
  (sigma 2): a shift the background model sees as a change rather than as noise before it
  can adapt. The slow daylight drift of the ``sunny`` and ``cloudy`` presets stays an order
  of magnitude below (at most about 0.1 % and 0.5 % per second); a cloud-shadow edge of
  ``sunny_clouds`` dims the ground under it by about a third within two seconds.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable

import numpy as np

from omnibench.clips.model import FrameConditions
from omnibench.clips.synth.background import GROUND, Background

WINDOW_S = 1.0
EVENT_THRESHOLD = 0.02
SAMPLES = 4096
_LUMA = np.array((0.299, 0.587, 0.114), np.float32)  # radiance buffers are RGB


class GroundLightMeter:
    """The ground illumination of a view, sampled at fixed ground pixels.

    Parameters
    ----------
    background : Background
        Static layers of the ERP reference view (ambient and direct-sun radiance, hit points).
    drift : callable
        Global illumination factor at time ``t`` (seconds).
    sun_factor : callable, optional
        ``sun_factor(xz, t)``: direct-sun factor in ``(0, 1]`` at world ground points
        ``xz`` (N, 2) at time ``t`` (moving cloud shadows); None when there are no clouds.
    """

    def __init__(self, background: Background, drift: Callable[[float], float],
                 sun_factor: Callable[[np.ndarray, float], np.ndarray] | None = None) -> None:
        ground = np.flatnonzero(background.kind == GROUND)
        if ground.size == 0:
            raise ValueError("the view shows no ground")
        pick = ground[np.unique(np.linspace(0, ground.size - 1, min(SAMPLES, ground.size)).round().astype(np.int64))]
        self.ambient = background.ambient[pick] @ _LUMA
        self.sun = background.sun[pick] @ _LUMA
        self.xz = np.ascontiguousarray(background.hit_xz[pick], dtype=np.float32)
        self.drift, self.sun_factor = drift, sun_factor

    def luminance(self, t: float) -> np.ndarray:
        """``L(p)`` at the sampled ground pixels at time ``t`` (radiance units, not grey levels)."""
        sun = self.sun if self.sun_factor is None else self.sun * self.sun_factor(self.xz, t)
        return self.drift(t) * (self.ambient + sun)

    def conditions(self, num_frames: int, fps: float) -> FrameConditions:
        """Light change and lighting-event flag of every frame of a clip (module docstring)."""
        n = max(1, int(round(WINDOW_S * fps)))
        history: deque[np.ndarray] = deque(maxlen=n + 1)
        change = np.zeros(num_frames)
        for k in range(num_frames):
            history.append(self.luminance(k / fps))
            now, before = history[-1], history[0]
            change[k] = float(np.mean(np.abs(now - before) / np.maximum(before, 1e-6)))
        return FrameConditions(change, change > EVENT_THRESHOLD, n, EVENT_THRESHOLD)
