"""Figures read at a glance: legends outside the axes, one look per method and per tracker, linear distances.

Each figure function is run on a small tidy table while its module's ``render`` is wrapped, so the
test sees the matplotlib figure, drawn, before it is turned into PNG/SVG bytes: legend boxes are
checked against every axes' plot area, tick labels, axis labels and title (display coordinates), and
the lines' colours and styles are read back from the artists.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import matplotlib.colors as mcolors
import numpy as np
import pandas as pd
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.container import ErrorbarContainer
from matplotlib.lines import Line2D

from omnibench.reporting.figures import detection_rate, false_positives, operating_curves, timing, tracking
from omnibench.reporting.reference import load_paper_reference
from omnibench.reporting.style import MethodStyles, pipeline_styles

PAPER = load_paper_reference()
#: Seven methods, as in a run of [P]'s four and three others.
SEVEN = [("proposed", "proposed"), ("con1", "con1"), ("con2", "con2"), ("con3", "con3"), ("mog2", "mog2"),
         ("frame_difference", "frame_difference"), ("s3", "horn_schunck")]
CLASSES = ("vehicle", "pedestrian", "cyclist", "wheelchair")


@pytest.fixture(scope="module")
def styles() -> MethodStyles:
    return MethodStyles(SEVEN)


@contextmanager
def captured(module, monkeypatch) -> Iterator[list]:
    """Figures handed to ``module.render``, drawn, before they are closed."""
    figures = []
    original = module.render

    def keep(fig, *args, **kwargs):
        FigureCanvasAgg(fig).draw()  # figures are plain Figure objects: give them a raster canvas to measure on
        figures.append(_Snapshot(fig))
        return original(fig, *args, **kwargs)

    monkeypatch.setattr(module, "render", keep)
    yield figures


class _Snapshot:
    """What the checks need from a drawn figure (kept after the figure is closed)."""

    def __init__(self, fig) -> None:
        renderer = fig.canvas.get_renderer()  # the Agg canvas attached in ``keep``
        self.axes = [ax for ax in fig.axes if ax.get_visible()]
        self.legends = [ax.get_legend() for ax in self.axes if ax.get_legend() is not None] + list(fig.legends)
        self.legend_boxes = [legend.get_window_extent(renderer) for legend in self.legends]
        self.occupied = []
        for ax in self.axes:
            self.occupied += [("plot area", ax.bbox), ("x axis", ax.xaxis.get_tightbbox(renderer)),
                              ("y axis", ax.yaxis.get_tightbbox(renderer))]
            if ax.get_title():
                self.occupied.append(("title", ax.title.get_window_extent(renderer)))
            if ax.get_title(loc="left"):
                self.occupied.append(("title", ax._left_title.get_window_extent(renderer)))
        self.entries = [_entries(ax) for ax in self.axes]


def _entries(ax) -> dict[str, Line2D]:
    """Legend label -> the line drawn for it (an error bar's data line), [P]'s reference lines left out."""
    out = {}
    for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
        line = handle.lines[0] if isinstance(handle, ErrorbarContainer) else handle
        if isinstance(line, Line2D) and not label.startswith("[P]"):
            out[label] = line
    return out


def assert_legends_outside(shot: _Snapshot) -> None:
    assert shot.legends, "the figure has a legend"
    for box in shot.legend_boxes:
        for what, other in shot.occupied:
            if other is not None:
                assert not box.overlaps(other), f"legend over the {what}"


def assert_distinct_looks(lines: dict[str, Line2D], colour: bool = True) -> None:
    """Every line differs from the others in line style (dash pattern), and in colour unless ``colour`` is false."""
    assert len(lines) >= 2
    colours = {label: mcolors.to_hex(line.get_color()) for label, line in lines.items()}
    dashes = {label: (line.get_linestyle(), tuple(np.round(line._dash_pattern[1] or (), 2)))
              for label, line in lines.items()}
    if colour:
        assert len(set(colours.values())) == len(lines), colours
    assert len(set(dashes.values())) == len(lines), dashes


def _dr_table(methods=SEVEN) -> pd.DataFrame:
    rng = np.random.default_rng(5)
    rows = []
    for method, _ in methods:
        for cls in CLASSES:
            for lo in range(0, 35, 5):
                rate = float(rng.uniform(0.3, 0.95))
                rows.append({"method": method, "cls": cls, "bin_lo_m": float(lo), "bin_hi_m": lo + 5.0, "rate": rate,
                             "ci_lo": rate - 0.1, "ci_hi": min(1.0, rate + 0.05), "n": 20})
    return pd.DataFrame(rows)


def _diffs() -> pd.DataFrame:
    rng = np.random.default_rng(2)
    rows = []
    for tracker in ("paper_kalman", "sort"):
        for track_id, cls in enumerate(CLASSES, start=1):
            for k in range(40):
                rows.append({"method": "proposed", "tracker": tracker, "clip_id": "c1", "track_id": track_id,
                             "cls": cls, "frame": k, "diff_px": float(rng.exponential(1.5))})
    rows.append({**rows[-1], "frame": 40, "diff_px": 400.0})  # one far outlier
    return pd.DataFrame(rows)


def test_all_methods_detection_rate_highlights_the_paper_methods_and_keeps_its_legend_outside(styles, monkeypatch):
    with captured(detection_rate, monkeypatch) as shots:
        fig = detection_rate.detection_rate_all_methods(_dr_table(), styles, PAPER)
    (shot,) = shots
    assert_legends_outside(shot)
    assert len(shot.axes) == 4 and len({round(ax.bbox.x0) for ax in shot.axes}) == 2  # two panels per row
    for entries in shot.entries:
        full = {lab: line for lab, line in entries.items() if (line.get_alpha() or 1.0) == 1.0}
        faint = {lab: line for lab, line in entries.items() if lab not in full}
        assert sorted(full) == ["con1", "con2", "con3", "proposed"]
        assert sorted(faint) == ["frame_difference (no bars)", "mog2 (no bars)", "s3 (no bars)"]
        assert all(line.get_alpha() < 0.5 for line in faint.values())
        assert_distinct_looks(full)
    legend_labels = [t.get_text() for t in shot.legends[0].get_texts()]
    assert legend_labels[:4] == ["proposed", "con1", "con2", "con3"] and legend_labels[-1].startswith("[P]")
    assert "drawn faint" in fig.caption and "mog2" in fig.caption


def test_few_methods_are_all_drawn_in_full(monkeypatch):
    few = [("proposed", "proposed"), ("mog2", "mog2")]
    with captured(detection_rate, monkeypatch) as shots:
        fig = detection_rate.detection_rate_all_methods(_dr_table(few), MethodStyles(few), PAPER)
    assert all(sorted(e) == ["mog2", "proposed"] for e in shots[0].entries)
    assert "faint" not in fig.caption
    no_paper = [(f"b{i}", f"baseline_{i}") for i in range(6)]
    assert detection_rate.highlighted([m for m, _ in no_paper], MethodStyles(no_paper)) == ["b0", "b1", "b2", "b3"]


def test_one_method_detection_rate_legend_is_outside(styles, monkeypatch):
    with captured(detection_rate, monkeypatch) as shots:
        detection_rate.detection_rate_one_method(_dr_table(), "proposed", styles, PAPER)
    assert_legends_outside(shots[0])
    classes = shots[0].entries[0]
    assert_distinct_looks(classes, colour=False)  # the method's colour; one line style and marker per class
    assert len({line.get_marker() for line in classes.values()}) == len(classes)


def test_position_difference_figures_draw_each_tracker_its_own_way(styles, monkeypatch):
    with captured(tracking, monkeypatch) as shots:
        tracking.position_difference_over_time(_diffs(), styles, PAPER)
        ecdf = tracking.position_difference_distribution(_diffs(), styles, PAPER)
    examples, distribution = shots
    for shot in shots:
        assert_legends_outside(shot)
    assert len(examples.axes) == len(CLASSES)
    for entries in [*examples.entries, *distribution.entries]:
        assert len(entries) == 2 and all(("paper_kalman" in lab) != ("sort" in lab) for lab in entries)
        assert_distinct_looks(entries)
    looks = [{lab.split(" (")[0]: mcolors.to_hex(line.get_color()) for lab, line in e.items()}
             for e in examples.entries]
    assert all(look == looks[0] for look in looks)  # a pipeline keeps its colour in every panel
    ax = distribution.axes[0]
    assert ax.get_xscale() == "linear" and ax.get_xlim()[0] == 0
    assert ax.get_xlim()[1] < 50  # the 400 px outlier does not squeeze the rest
    assert "400.0 px" in ecdf.caption


def test_timing_stages_have_distinct_colours_and_no_hatches(styles, monkeypatch):
    stages = ("gamma", "erp", "background", "morphology", "contours", "tracking", "custom")
    rows = [{"method": m, "stage": s, "ms_per_frame": 1.0 + i} for m, _ in SEVEN[:3] for i, s in enumerate(stages)]
    with captured(timing, monkeypatch) as shots:
        timing.timing_figure(pd.DataFrame(rows), PAPER, "CPU", None, styles)
    (shot,) = shots
    assert_legends_outside(shot)
    bars = shot.axes[0].patches
    assert bars and all(not bar.get_hatch() for bar in bars)
    by_stage = {}
    for container in shot.axes[0].containers:
        by_stage[container.get_label()] = {mcolors.to_hex(bar.get_facecolor()) for bar in container}
    assert all(len(c) == 1 for c in by_stage.values()) and len({c.pop() for c in by_stage.values()}) == len(stages)
    greys = [s for s, c in timing.STAGE_COLOURS.items() if len(set(c[1:3] + c[3:5] + c[5:7])) == 1 and s != "read"]
    assert not greys


def test_false_positive_and_sweep_legends_are_outside(styles, monkeypatch):
    fp = pd.DataFrame([{"method": m, "fp_rate": 0.1 + 0.02 * i, "ci_lo": 0.05, "ci_hi": 0.2 + 0.02 * i, "fp": 5,
                        "tp": 40, "fp_per_frame": 0.1} for i, (m, _) in enumerate(SEVEN)])
    with captured(false_positives, monkeypatch) as shots:
        false_positives.false_positive_figure(fp, dict(SEVEN), PAPER, styles)
    assert_legends_outside(shots[0])
    sweep = pd.DataFrame([{"method": m, "label": f"{m}[{k}]", "dr": 0.5 + 0.05 * k, "dr_low": 0.45, "dr_high": 0.9,
                           "fp_rate": 0.05 * k + 0.01, "fp_rate_low": 0.0, "fp_rate_high": 0.3,
                           "ms_per_frame": 10.0 + k} for m in ("proposed", "con1") for k in range(4)])
    sens = pd.DataFrame([{"method": m, "value": float(k), "n_points": 1, "dr": 0.5, "fp_rate": 0.1,
                          "ms_per_frame": 10.0} for m in ("proposed", "con1") for k in range(3)])
    with captured(operating_curves, monkeypatch) as shots:
        operating_curves.operating_curve_figure(sweep, styles, "fp", [("[P] 5.8 %", 0.058)])
        operating_curves.sensitivity_figure(sens, "T_h", styles)
    for shot in shots:
        assert_legends_outside(shot)


def test_pipelines_get_distinct_looks_independent_of_row_order(styles):
    pairs = [("proposed", "paper_kalman"), ("proposed", "sort"), ("con1", "sort")]
    a, b = pipeline_styles(pairs, styles), pipeline_styles(pairs[::-1], styles)
    assert a == b
    looks = list(a.values())
    for attribute in ("colour", "marker", "linestyle"):
        assert len({str(getattr(look, attribute)) for look in looks}) == len(looks)
    assert styles.paper == ("proposed", "con1", "con2", "con3")
