"""``seam_box`` gives the box of the widest-gap rule on any pixel set: straddling the seam, full width, one column."""

from __future__ import annotations

import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.synth.truth import seam_box


def reference_box(pixels: np.ndarray, width: int) -> Box:
    """The rule written with ``np.unique``: the box starts after the widest circular run of empty columns."""
    cols = np.unique(pixels % width)
    rows = pixels // width
    if cols.size == width:
        x0, span = 0, width
    else:
        gaps = np.diff(np.concatenate([cols, cols[:1] + width]))
        g = int(np.argmax(gaps))
        x0 = int(cols[(g + 1) % cols.size])
        span = int(cols[g]) + (width if cols[g] < x0 else 0) - x0 + 1
    return Box(float(x0), float(rows.min()), float(span), float(rows.max() - rows.min() + 1))


@pytest.mark.parametrize("seed", range(30))
def test_seam_box_equals_the_widest_gap_rule(seed):
    rng = np.random.default_rng(seed)
    width, height = 64, 16
    kind = seed % 3
    if kind == 0:  # a blob across the seam
        cols = rng.integers(-6, 6, 40) % width
    elif kind == 1:  # scattered columns
        cols = rng.integers(0, width, int(rng.integers(1, 50)))
    else:  # every column
        cols = np.concatenate([np.arange(width), rng.integers(0, width, 10)])
    rows = rng.integers(0, height, cols.size)
    pixels = (rows * width + cols).astype(np.int64)
    assert seam_box(pixels, width) == reference_box(pixels, width)


def test_a_blob_across_the_seam_starts_left_of_it():
    width = 10
    pixels = np.array([0 * width + 8, 0 * width + 9, 1 * width + 0, 1 * width + 1])
    assert seam_box(pixels, width) == Box(8.0, 0.0, 4.0, 2.0)
