"""A pass reads each frame's label image once for all its jobs, a look-ahead detector's trailing frames included."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from omnibench.errors import OmnibenchError
from omnibench.evaluation.pixel import ScoredLabels
from omnibench.runner.clip_pass import PassLabels


def _clip(reads: list[int], broken: int | None = None):
    def label_mask(frame: int) -> np.ndarray:
        reads.append(frame)
        if frame == broken:
            raise OmnibenchError(f"labels frame {frame}", "unreadable")
        return np.random.default_rng(frame).choice(np.array([0, 50, 85, 170, 255], np.uint8), (16, 32))

    roi = np.full((16, 32), 255, np.uint8)
    roi[:4] = 0
    return SimpleNamespace(label_mask=label_mask, roi=roi, info=SimpleNamespace(source="synthetic:test"))


def test_each_frame_and_size_is_read_once_while_a_lagging_job_trails_by_its_latency():
    reads: list[int] = []
    clip = _clip(reads)
    labels = PassLabels(clip, lookback=1)
    asked = []
    for i in range(6):  # two jobs on frame i, a look-ahead job one frame behind, one job at half size
        asked += [(i, (32, 16)), (i, (32, 16)), (i - 1, (32, 16)), (i, (16, 8))]
    for frame, size in asked:
        if frame < 0:
            continue
        got = labels.at(frame, size)
        want = ScoredLabels.of(clip.label_mask(frame), clip.roi, size, "x")
        reads.pop()  # the reference read above
        assert got.n_counted == want.n_counted and np.array_equal(got.positive, want.positive)
        assert np.array_equal(got.shadow, want.shadow)
    assert reads == [f for i in range(6) for f in (i, i)]  # frame i once at each of the two sizes
    assert labels.held_frames == [4, 5]


def test_an_unreadable_label_image_fails_every_job_that_asks():
    reads: list[int] = []
    labels = PassLabels(_clip(reads, broken=2), lookback=0)
    for _ in range(2):
        with pytest.raises(OmnibenchError, match="labels frame 2"):
            labels.at(2, (32, 16))
    assert reads == [2, 2]
