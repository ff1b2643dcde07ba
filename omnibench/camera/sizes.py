"""Validation of ``(width, height)`` image sizes given to the camera models."""

from __future__ import annotations

from typing import Any

import numpy as np

from omnibench.errors import OmnibenchError


def image_size(size: Any, where: str) -> tuple[int, int]:
    """``size`` as ``(width, height)`` positive ints, or :class:`OmnibenchError` naming ``where``.

    Accepts any two-element sequence of integral numbers (``[1280, 640]`` from YAML,
    ``(1280, 640)``, numpy integers); rejects fractions, booleans and non-positive values.
    """
    try:
        width, height = size
        ok = all(
            (isinstance(v, int | np.integer) and not isinstance(v, bool)) or (isinstance(v, float) and v.is_integer())
            for v in (width, height)
        )
    except (TypeError, ValueError):
        ok = False
    if not ok or width <= 0 or height <= 0:
        raise OmnibenchError(where, f"must be [width, height] in positive integers, got {size!r}")
    return int(width), int(height)
