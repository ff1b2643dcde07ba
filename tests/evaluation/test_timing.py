"""Per-stage timing statistics with warm-up frames excluded."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from omnibench.evaluation.timing import TOTAL, pool, stage_samples, summarise
from omnibench.records import TIMING_COLUMNS


def table(frames, stage, ms):
    return pd.DataFrame({"frame": frames, "stage": stage, "ms": ms}).astype(TIMING_COLUMNS)


def test_warmup_frames_excluded_and_total_is_the_per_frame_sum():
    frames = np.arange(20)
    t = pd.concat([table(frames, "background", np.where(frames < 5, 100.0, frames.astype(float))),
                   table(frames, "contours", np.ones(20))])
    s = stage_samples(t, warmup_frames=5)
    assert s["background"].tolist() == list(range(5, 20))
    assert s[TOTAL].tolist() == [f + 1.0 for f in range(5, 20)]
    summary = summarise(s)
    assert summary["background"].median_ms == 12.0
    assert summary["background"].p95_ms == pytest.approx(np.percentile(np.arange(5, 20), 95))
    assert summary[TOTAL].frames == 15


def test_warmup_counts_from_the_first_frame_of_the_job_and_pooling_concatenates():
    a = stage_samples(table(np.arange(100, 110), "erp", np.arange(10.0)), warmup_frames=3)
    b = stage_samples(table(np.arange(10), "erp", np.full(10, 50.0)), warmup_frames=3)
    assert a["erp"].tolist() == [3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
    pooled = pool([a, b])
    assert len(pooled["erp"]) == 14 and summarise(pooled)["erp"].median_ms == pytest.approx((9.0 + 50.0) / 2)
    assert stage_samples(table([], "erp", []), 3) == {}
