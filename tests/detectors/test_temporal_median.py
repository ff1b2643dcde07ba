"""Con1-R's and Con2-R's median background equals ``np.median`` over the frames, value for value."""

from __future__ import annotations

import numpy as np
import pytest

from omnibench.detectors.temporal import MedianBackground, temporal_median


@pytest.mark.parametrize("count", [1, 2, 3, 4, 7, 8, 50])
def test_the_median_of_uint8_frames_equals_numpys(count):
    rng = np.random.default_rng(count)
    frames = [rng.integers(0, 256, (13, 17), dtype=np.uint8) for _ in range(count)]
    frames[0][0, :4] = (255, 0, 255, 0)  # extremes, and ties of the two middle samples below
    want = np.median(np.stack(frames), axis=0).astype(np.float32)
    got = temporal_median(frames)
    assert got.dtype == np.float32 and got.shape == (13, 17)
    assert np.array_equal(got, want)


def test_half_levels_come_from_two_middle_samples():
    frames = [np.full((1, 2), v, np.uint8) for v in (10, 11, 200, 0)]
    assert temporal_median(frames).tolist() == [[10.5, 10.5]]


def test_the_background_appears_after_its_frames():
    background = MedianBackground(3)
    for v in (5, 9, 7):
        assert background.background is None
        background.add(np.full((2, 2), v, np.uint8))
    assert background.background.tolist() == [[7.0, 7.0], [7.0, 7.0]]
