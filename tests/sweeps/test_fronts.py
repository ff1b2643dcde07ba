"""Pareto fronts, the DR at a given FP rate and the sensitivity tables against hand-made tables (``docs/sweeps.md``)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from omnibench.sweeps.operating_points import AT_POINT, INTERPOLATED, NO_FRONT, NOT_REACHED, rate_at, rates_at_levels
from omnibench.sweeps.pareto import front, pareto_mask, with_fronts
from omnibench.sweeps.sensitivity import sensitivity, swept_parameters


@pytest.mark.parametrize(("cost", "rate", "expected"), [
    # (0.15, 0.4) is beaten by (0.1, 0.5); (0.3, 0.7) by (0.2, 0.8)
    ([0.1, 0.2, 0.15, 0.3], [0.5, 0.8, 0.4, 0.7], [True, True, False, False]),
    # identical points dominate neither: both stay
    ([0.1, 0.1, 0.2], [0.5, 0.5, 0.6], [True, True, True]),
    # the same FP rate: only the higher rate stays
    ([0.1, 0.1], [0.5, 0.6], [False, True]),
    # the same rate: only the lower FP rate stays
    ([0.1, 0.2], [0.5, 0.5], [True, False]),
    ([0.3], [0.2], [True]),
    # an undefined coordinate puts a point on no front and dominates nothing
    ([0.1, math.nan, 0.2], [0.5, 0.9, math.nan], [True, False, False]),
    ([], [], []),
])
def test_pareto_mask_keeps_exactly_the_points_nothing_beats(cost, rate, expected):
    assert pareto_mask(np.array(cost), np.array(rate)).tolist() == expected


def test_fronts_are_per_method():
    table = pd.DataFrame({"method": ["a", "a", "b"], "fp_rate": [0.1, 0.2, 0.3], "dr": [0.5, 0.4, 0.1],
                          "ms_per_frame": [3.0, 1.0, 2.0]})
    out = with_fronts(table)
    assert out["front_fp"].tolist() == [True, False, True]  # b's point is beaten only by another method's
    assert out["front_ms"].tolist() == [True, True, True]


FRONT = dict(fp=[0.02, 0.06, 0.10], dr=[0.6, 0.8, 0.9], dr_low=[0.5, 0.7, 0.85], dr_high=[0.7, 0.9, 0.95])


@pytest.mark.parametrize(("target", "status", "dr", "low", "high"), [
    (0.058, INTERPOLATED, 0.79, 0.69, 0.89),   # w = 0.95 between (0.02, 0.6) and (0.06, 0.8)
    (0.08, INTERPOLATED, 0.85, 0.775, 0.925),  # halfway between the last two
    (0.06, AT_POINT, 0.8, 0.7, 0.9),
    (0.02, AT_POINT, 0.6, 0.5, 0.7),           # the ends of the range are reached
    (0.10, AT_POINT, 0.9, 0.85, 0.95),
])
def test_rate_at_interpolates_along_the_front(target, status, dr, low, high):
    r = rate_at(FRONT["fp"], FRONT["dr"], FRONT["dr_low"], FRONT["dr_high"], target)
    assert r.status == status
    assert (r.dr, r.dr_low, r.dr_high) == pytest.approx((dr, low, high))
    assert (r.fp_min, r.fp_max) == (0.02, 0.10)


@pytest.mark.parametrize("target", [0.113, 0.103, 0.01, 0.0])
def test_rate_outside_the_fp_range_is_not_reached(target):
    r = rate_at(FRONT["fp"], FRONT["dr"], FRONT["dr_low"], FRONT["dr_high"], target)
    assert r.status == NOT_REACHED
    assert math.isnan(r.dr) and math.isnan(r.dr_low) and math.isnan(r.dr_high)


def test_rate_at_does_not_depend_on_the_order_of_the_points():
    order = [2, 0, 1]
    shuffled = {k: [v[i] for i in order] for k, v in FRONT.items()}
    r = rate_at(shuffled["fp"], shuffled["dr"], shuffled["dr_low"], shuffled["dr_high"], 0.058)
    assert r.dr == pytest.approx(0.79)


def test_a_single_point_is_reached_only_at_its_own_fp_rate():
    assert rate_at([0.05], [0.7], [0.6], [0.8], 0.05).status == AT_POINT
    r = rate_at([0.05], [0.7], [0.6], [0.8], 0.058)
    assert r.status == NOT_REACHED and (r.fp_min, r.fp_max) == (0.05, 0.05)


def test_identical_points_count_once():
    r = rate_at([0.02, 0.02, 0.06], [0.6, 0.6, 0.8], [0.5, 0.5, 0.7], [0.7, 0.7, 0.9], 0.04)
    assert (r.status, r.dr, r.dr_low, r.dr_high) == (INTERPOLATED, pytest.approx(0.7), pytest.approx(0.6),
                                                     pytest.approx(0.8))


def test_an_end_without_interval_gives_none():
    r = rate_at([0.02, 0.06], [0.6, 0.8], [math.nan, 0.7], [0.7, 0.9], 0.04)
    assert r.dr == pytest.approx(0.7) and math.isnan(r.dr_low) and r.dr_high == pytest.approx(0.8)


def test_no_point_is_no_front():
    assert rate_at([], [], [], [], 0.058).status == NO_FRONT
    assert rate_at([math.nan], [0.5], [0.4], [0.6], 0.058).status == NO_FRONT


def test_rates_at_levels_use_the_front_only():
    # a's dominated points (0.04, 0.5) and (0.08, 0.7) would change both answers if they were kept
    table = pd.DataFrame({
        "method": ["a"] * 5 + ["b"],
        "label": ["a1", "a2", "a3", "a4", "a5", "b1"],
        "fp_rate": [0.02, 0.04, 0.06, 0.10, 0.08, 0.113],
        "dr": [0.6, 0.5, 0.8, 0.9, 0.7, 0.75],
        "dr_low": [0.5, 0.4, 0.7, 0.85, 0.6, 0.7],
        "dr_high": [0.7, 0.6, 0.9, 0.95, 0.8, 0.8],
    })
    assert front(table, "a")["fp_rate"].tolist() == [0.02, 0.06, 0.10]
    out = rates_at_levels(table, [("Proposed 5.8 %", 0.058), ("Con 1 11.3 %", 0.113), ("x", 0.08)])
    assert out["method"].tolist() == ["a", "a", "a", "b", "b", "b"]
    assert out["status"].tolist() == [INTERPOLATED, NOT_REACHED, INTERPOLATED, NOT_REACHED, AT_POINT, NOT_REACHED]
    assert out["dr"].iloc[0] == pytest.approx(0.79)
    assert out["dr"].iloc[2] == pytest.approx(0.85)
    assert out["dr"].iloc[4] == pytest.approx(0.75)
    # the best measured point at each level: the highest rate at an FP rate at most the level
    assert out["best_label"].fillna("").tolist() == ["a1", "a4", "a3", "", "b1", ""]
    assert out["best_dr"].fillna(-1).tolist() == [0.6, 0.9, 0.8, -1, 0.75, -1]


def test_sensitivity_averages_the_other_parameters():
    table = pd.DataFrame({
        "method": ["a", "a", "a", "a", "b"],
        "param.t": [1, 1, 2, 2, None],
        "param.k": ["x", "y", "x", "y", "z"],
        "dr": [0.2, 0.4, 0.6, 1.0, 0.5],
        "fp_rate": [0.1, 0.3, 0.0, 0.2, 0.5],
        "ms_per_frame": [1.0, 3.0, 2.0, 2.0, 9.0],
    })
    assert swept_parameters(table) == ["t", "k"]
    t = sensitivity(table, "t")
    assert t["method"].tolist() == ["a", "a"]  # b does not sweep t
    assert t["value"].tolist() == [1, 2] and t["n_points"].tolist() == [2, 2]
    assert t["dr"].tolist() == pytest.approx([0.3, 0.8])
    assert t["fp_rate"].tolist() == pytest.approx([0.2, 0.1])
    assert t["ms_per_frame"].tolist() == pytest.approx([2.0, 2.0])
    k = sensitivity(table, "k")
    assert list(zip(k["method"], k["value"], k["n_points"], strict=True)) == [("a", "x", 2), ("a", "y", 2),
                                                                             ("b", "z", 1)]
