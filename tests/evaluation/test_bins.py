"""Distance bins: one value names a bin in metrics.json and reads it back; the typed reads of a rate section."""

from __future__ import annotations

import math

import pytest

from omnibench.evaluation.bins import DistanceBin, bins_of
from omnibench.evaluation.detection_rate import DetectionRateCell, RateCI, bin_labels
from omnibench.evaluation.families.detection_rate import cell_at, class_bins, pooled_within
from omnibench.evaluation.families.motion import state_cells


@pytest.mark.parametrize(("label", "found"), [("0-5", DistanceBin(0.0, 5.0)), ("12.5-15", DistanceBin(12.5, 15.0)),
                                              (">=35", None), ("<5", None), ("all", None), ("unknown", None),
                                              ("-", None), ("5-", None), ("10-5", None), ("5.0-10", None)])
def test_parse_reads_back_the_labels_it_makes_and_nothing_else(label, found):
    assert DistanceBin.parse(label) == found
    if found is not None:
        assert found.label == label


def test_bins_of_edges_name_the_finite_bins_of_the_section():
    bins = bins_of([0.0, 5.0, 12.5, 35.0])
    assert bins == [DistanceBin(0, 5), DistanceBin(5, 12.5), DistanceBin(12.5, 35)]
    assert [b.label for b in bins] == ["0-5", "5-12.5", "12.5-35"]
    assert bin_labels([0.0, 5.0, 12.5, 35.0]) == ["0-5", "5-12.5", "12.5-35", ">=35", "unknown"]
    assert bin_labels([5.0, 10.0]) == ["<5", "5-10", ">=10", "unknown"]
    assert sorted([DistanceBin(10, 15), DistanceBin(0, 5), DistanceBin(5, 10)])[0] == DistanceBin(0, 5)


@pytest.mark.parametrize(("lo", "hi"), [(5.0, 5.0), (10.0, 5.0), (-1.0, 5.0), (0.0, math.inf)])
def test_a_bin_needs_finite_increasing_edges(lo, hi):
    with pytest.raises(ValueError, match="finite edges"):
        DistanceBin(lo, hi)


def _cell(hits: int, total: int) -> DetectionRateCell:
    rc = RateCI(hits / total, math.nan, math.nan, hits, total)
    return DetectionRateCell(frame=rc, object=rc)


def test_typed_reads_of_a_rate_section():
    summary = {"all": {"0-5": _cell(9, 10), "5-10": _cell(1, 10), "25-30": _cell(0, 5), ">=35": _cell(0, 7),
                       "all": _cell(10, 32)}}
    assert cell_at(summary) == _cell(10, 32)
    assert cell_at(summary, "all", "unknown") is None and cell_at(summary, "vehicle") is None
    assert class_bins(summary, "vehicle") == {}
    assert pooled_within(class_bins(summary), 10.0) == (0.5, 20)  # 0-5 and 5-10 only
    assert pooled_within(class_bins(summary), 30.0) == (10 / 25, 25)  # >=35 and all never count
    rate, n = pooled_within({}, 25.0)
    assert math.isnan(rate) and n == 0
    assert state_cells(None, "moving") == {} and state_cells({"moving": summary}, "waiting") == {}
    assert cell_at(state_cells({"moving": summary}, "moving")) == _cell(10, 32)
