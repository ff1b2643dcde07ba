"""Figure functions: valid PNG/SVG, deterministic, CI bars from the bounds, paper values only as reference."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import cv2
import numpy as np
import pandas as pd
import pytest

from omnibench.errors import OmnibenchError
from omnibench.reporting.figures import detection_rate, false_positives, timing, tracking
from omnibench.reporting.figures.common import error_bars, slug
from omnibench.reporting.reference import load_paper_reference
from omnibench.reporting.style import MethodStyles

METHODS = [("proposed", "proposed"), ("con1", "con1"), ("s3", "horn_schunck")]
PAPER = load_paper_reference()


@pytest.fixture(scope="module")
def styles() -> MethodStyles:
    return MethodStyles(METHODS)


def _dr_table() -> pd.DataFrame:
    rng = np.random.default_rng(3)
    rows = []
    for method, _ in METHODS:
        for cls in ("pedestrian", "vehicle", "cyclist"):
            for lo in range(0, 35, 5):
                rate = float(rng.uniform(0.4, 1.0))
                rows.append({"method": method, "cls": cls, "bin_lo_m": float(lo), "bin_hi_m": lo + 5.0, "rate": rate,
                             "ci_lo": rate - 0.1, "ci_hi": min(1.0, rate + 0.05), "n": 12})
    rows[0].update(rate=np.nan, ci_lo=np.nan, ci_hi=np.nan, n=0)
    return pd.DataFrame(rows)


def _decodes(png: bytes) -> np.ndarray:
    image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    assert image is not None and image.shape[0] > 100 and image.shape[1] > 100
    assert image.std() > 5  # not blank
    return image


def test_detection_rate_figures_are_valid_and_deterministic(styles):
    dr = _dr_table()
    one = detection_rate.detection_rate_one_method(dr, "proposed", styles, PAPER)
    again = detection_rate.detection_rate_one_method(dr, "proposed", styles, PAPER)
    every = detection_rate.detection_rate_all_methods(dr, styles, PAPER)
    for fig in (one, every):
        _decodes(fig.png)
        assert ET.fromstring(fig.svg).tag.endswith("svg")
        assert "reference" in fig.caption
    assert one.png == again.png and one.svg == again.svg
    assert one.name == "detection_rate_proposed" and "Fig. 16" in one.caption
    assert "Fig. 19" in every.caption


def test_error_bars_are_distances_to_the_bounds():
    rate = pd.Series([0.5, 0.9, np.nan])
    lo = pd.Series([0.4, np.nan, np.nan])
    hi = pd.Series([0.7, 1.0, np.nan])
    lower, upper = error_bars(rate, lo, hi)
    assert lower == pytest.approx([0.1, np.nan, np.nan], nan_ok=True)  # no interval: no bar, not a zero-width one
    assert upper == pytest.approx([0.2, np.nan, np.nan], nan_ok=True)


def test_missing_column_is_one_clear_error(styles):
    with pytest.raises(OmnibenchError, match="ci_lo"):
        detection_rate.detection_rate_all_methods(_dr_table().drop(columns="ci_lo"), styles, PAPER)


def _fp_table() -> pd.DataFrame:
    return pd.DataFrame([
        {"method": "s3", "fp_rate": 0.2, "ci_lo": 0.15, "ci_hi": 0.26, "fp": 20, "tp": 80, "fp_per_frame": 0.4},
        {"method": "con1", "fp_rate": 0.125, "ci_lo": np.nan, "ci_hi": np.nan, "fp": 5, "tp": 35, "fp_per_frame": 0.1},
        {"method": "proposed", "fp_rate": 0.05, "ci_lo": 0.02, "ci_hi": 0.08, "fp": 2, "tp": 38, "fp_per_frame": 0.04},
    ])


def test_fp_table_has_one_row_per_method_and_paper_values_only_in_the_reference_column(styles):
    table = false_positives.false_positive_table(_fp_table(), dict(METHODS), PAPER, styles)
    assert list(table["method"]) == ["proposed", "con1", "s3"]
    assert list(table["FP rate (%)"]) == ["5.0", "12.5", "20.0"]
    assert list(table[false_positives.PAPER_COLUMN]) == ["5.8", "11.3", ""]
    assert list(table["CI (%)"]) == ["2.0 to 8.0", "", "15.0 to 26.0"]
    ours = table.drop(columns=[false_positives.PAPER_COLUMN]).to_numpy().ravel()
    assert "5.8" not in ours and "11.3" not in ours
    fig = false_positives.false_positive_figure(_fp_table(), dict(METHODS), PAPER, styles)
    _decodes(fig.png)
    assert "Table 1" in fig.caption


def _diffs() -> pd.DataFrame:
    rows = []
    for method, _ in METHODS:
        for track_id, (cls, length) in enumerate([("vehicle", 30), ("vehicle", 40), ("pedestrian", 25)], start=1):
            for k in range(length):
                rows.append({"method": method, "tracker": "kalman", "clip_id": "c1", "track_id": track_id, "cls": cls,
                             "frame": 10 + k, "diff_px": 1.0 + 0.5 * np.sin(k)})
    return pd.DataFrame(rows)


def test_example_track_is_the_longest_of_each_class():
    chosen = tracking.example_tracks(_diffs())
    picked = chosen.groupby(["method", "cls"])["track_id"].unique()
    assert all(list(v) == [2] for v in picked.xs("vehicle", level="cls"))
    assert all(list(v) == [3] for v in picked.xs("pedestrian", level="cls"))
    assert len(chosen) == len(METHODS) * (40 + 25)


def test_tracking_figures_render(styles):
    for fig in (tracking.position_difference_over_time(_diffs(), styles, PAPER),
                tracking.position_difference_distribution(_diffs(), styles, PAPER)):
        _decodes(fig.png)
        assert "1.67 px" in fig.caption


def test_timing_figure_and_stage_order(styles):
    rows = [{"method": m, "stage": s, "ms_per_frame": v} for m, _ in METHODS
            for s, v in (("contours", 1.0), ("gamma", 0.5), ("zeta", 0.2), ("background", 6.0))]
    assert timing.stage_order(pd.DataFrame(rows)["stage"]) == ["gamma", "background", "contours", "zeta"]
    fig = timing.timing_figure(pd.DataFrame(rows), PAPER, "Test CPU", {"proposed": (1280, 640)}, styles)
    _decodes(fig.png)
    assert "28 ms/frame" in fig.caption and "640x480" in fig.caption and "Test CPU" in fig.caption


def test_slug_never_merges_two_labels():
    assert slug("proposed") == "proposed"
    assert slug("a/b") != slug("a_b")
    assert slug("<script>").replace("-", "").replace("_", "").isalnum()
