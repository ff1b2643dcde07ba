"""Per-stage timing statistics with warm-up frames excluded."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from omnibench.evaluation.timing import (
    TOTAL,
    pool,
    pool_shared,
    shared_samples,
    stage_samples,
    summarise,
    summarise_shared,
)
from omnibench.records import TIMING_COLUMNS


def table(frames, stage, ms, shared_by=1):
    return pd.DataFrame({"frame": frames, "stage": stage, "ms": ms, "shared_by": shared_by}).astype(TIMING_COLUMNS)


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


def test_a_shared_stage_counts_in_full_and_is_also_amortised_over_the_jobs_that_shared_it():
    frames = np.arange(10)
    shared = pd.concat([table(frames, "erp", np.full(10, 6.0), shared_by=np.where(frames < 6, 3, 1)),
                        table(frames, "background", np.full(10, 2.0))])
    alone = table(frames, "erp", np.full(10, 4.0))
    a, b = stage_samples(shared, 2), stage_samples(alone, 2)
    assert a[TOTAL].tolist() == [8.0] * 8  # the shared stage's full time is in the job's total
    sa, sb = shared_samples(shared, 2), shared_samples(alone, 2)
    assert list(sa) == ["erp"] and sa["erp"].tolist() == [3, 3, 3, 3, 1, 1, 1, 1] and sb == {}
    pooled, counts = pool([a, b]), pool_shared([(a, sa), (b, sb)])
    assert counts["erp"].tolist() == [3] * 4 + [1] * 12
    erp = summarise_shared(pooled, counts)["erp"]
    assert erp.shared_frames == 4 and erp.frames == 16
    assert erp.jobs_mean == pytest.approx(24 / 16)
    assert erp.amortised_mean_ms == pytest.approx((4 * 2.0 + 4 * 6.0 + 8 * 4.0) / 16)


def test_a_table_without_the_shared_by_column_has_no_shared_stage():
    old = pd.DataFrame({"frame": np.arange(5), "stage": "erp", "ms": 1.0})
    assert shared_samples(old, 0) == {} and stage_samples(old, 0)["erp"].tolist() == [1.0] * 5
