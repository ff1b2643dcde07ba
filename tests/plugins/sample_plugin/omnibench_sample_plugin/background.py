"""The background model of the sample detector, in a module of its own (a plugin's helpers are fingerprinted too)."""

from __future__ import annotations

import numpy as np

#: How far a pixel must differ from the background, in gray levels, to be foreground (edited by the install test).
DEFAULT_THRESHOLD = 30


def running_average(background: np.ndarray | None, gray: np.ndarray, rate: float) -> np.ndarray:
    """The background after one frame: ``(1 - rate) B + rate G`` (the first frame itself)."""
    if background is None:
        return gray.astype(np.float32)
    return (1.0 - rate) * background + rate * gray.astype(np.float32)
