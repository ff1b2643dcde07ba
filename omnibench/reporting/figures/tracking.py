"""Differences between estimated and detected positions: [P] Figs. 17 and 18, and their distribution.

[P] Figs. 17-18 plot, for one vehicle, cyclist, pedestrian and wheelchair, the
difference between the tracker's position and the detected position over time; Sec.
V-B gives the mean over all tracks, 1.67 px. The harness's definition is the innovation
size ``|p_pred - p_det|`` over matched (track, detection) pairs (``docs/metrics.md``,
``docs/reconstructions.md#tracking-error-figures``, RECON). The paper's mean is drawn as a marked reference line.

Input table (tidy, one row per matched track and frame):

========= ====================================================
column    meaning
========= ====================================================
method    detector label
tracker   tracker label
clip_id   clip
track_id  track identity within the clip
cls       class of the track's majority ground-truth object
          (``unmatched`` when it never met one)
frame     0-based frame index
diff_px   ``|p_pred - p_det|`` in pixels (seam-aware for ERP)
========= ====================================================
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.axes import Axes

from omnibench.reporting.figures.common import (
    RenderedFigure,
    axes_title,
    class_order,
    legend_right,
    new_figure,
    panel_grid,
    render,
    require_columns,
)
from omnibench.reporting.figures.later import made_elsewhere
from omnibench.reporting.reference import PaperReference
from omnibench.reporting.style import REFERENCE_COLOUR, REFERENCE_LINESTYLE, MethodStyles, pipeline_styles

DIFF_COLUMNS = ("method", "tracker", "clip_id", "track_id", "cls", "frame", "diff_px")
#: Quantile of all position differences where the distribution's x axis ends.
ECDF_QUANTILE = 0.99


def example_tracks(diffs: pd.DataFrame) -> pd.DataFrame:
    """The example track of each class and pipeline: the longest one (ties: first clip, lowest id).

    Returns the rows of ``diffs`` that belong to the chosen tracks.
    """
    require_columns(diffs, DIFF_COLUMNS, "position-difference table")
    keys = ["method", "tracker", "cls", "clip_id", "track_id"]
    lengths = diffs.groupby(keys, sort=True, dropna=False).size().rename("length").reset_index()
    lengths = lengths.sort_values(["method", "tracker", "cls", "length", "clip_id", "track_id"],
                                  ascending=[True, True, True, False, True, True], kind="mergesort")
    chosen = lengths.drop_duplicates(["method", "tracker", "cls"])[keys]
    return diffs.merge(chosen, on=keys, how="inner")


@made_elsewhere
def position_difference_over_time(diffs: pd.DataFrame, styles: MethodStyles, paper: PaperReference) -> RenderedFigure:
    """[P] Figs. 17-18 analogue: one panel per class, the example track of every pipeline over time.

    Panels are stacked (time runs along a wide axis), each with its legend to the right naming
    the clip and track of every pipeline; each pipeline keeps one look in every panel
    (:func:`~omnibench.reporting.style.pipeline_styles`).

    Parameters
    ----------
    diffs : DataFrame
        Tidy position differences (columns :data:`DIFF_COLUMNS`).
    styles : MethodStyles
        Report-wide method styles (they order the pipelines).
    paper : PaperReference
        Supplies the 1.67 px reference line.
    """
    examples = example_tracks(diffs)
    classes = class_order(examples["cls"])
    looks = pipeline_styles(_pipelines(diffs), styles)
    fig, axes = panel_grid(len(classes), width_per=9.0, height_per=2.3, max_cols=1)
    for ax, cls in zip(axes, classes, strict=False):
        part = examples[examples["cls"] == cls]
        for pair, look in looks.items():
            track = part[(part["method"] == pair[0]) & (part["tracker"] == pair[1])].sort_values("frame")
            if track.empty:
                continue
            kwargs = look.line_kwargs()
            kwargs.update(markersize=2.5, linewidth=1.2)
            first = track.iloc[0]
            ax.plot(track["frame"] - track["frame"].iloc[0], track["diff_px"],
                    label=f"{_pipeline_label(*pair)} (clip {first['clip_id']}, track {int(first['track_id'])})",
                    **kwargs)
        _reference(ax, paper)
        axes_title(ax, cls, loc="left", fontsize=10)
        ax.set_xlabel("frames since track start")
        ax.set_ylabel("|p_pred - p_det| (px)")
        ax.grid(True, color="#dddddd", linewidth=0.6)
        legend_right(ax, fontsize=7)
    fig.suptitle("Estimated vs detected position, example tracks")
    fig.tight_layout()
    caption = ("Analogue of [P] Figs. 17 and 18: for each class, the longest track of every detector/tracker pair, "
               "difference between predicted and detected position per frame (definition RECON, docs/reconstructions.md#tracking-error-figures). "
               f"The dotted grey line is the paper's overall mean, {paper.mean_position_difference_px:g} px "
               "(reference, not measured).")
    return render(fig, "position_difference_examples", "Estimated vs detected position: example tracks", caption)


@made_elsewhere
def position_difference_distribution(diffs: pd.DataFrame, styles: MethodStyles,
                                     paper: PaperReference) -> RenderedFigure:
    """Distribution of ``|p_pred - p_det|`` over all matched pairs, per pipeline (empirical CDF).

    The x axis is linear from 0 (the difference is a distance, never negative) to the
    :data:`ECDF_QUANTILE` quantile of all pipelines, so the far tail does not squeeze the bulk;
    the caption gives the largest value. Parameters are those of :func:`position_difference_over_time`.
    """
    require_columns(diffs, DIFF_COLUMNS, "position-difference table")
    fig, ax = new_figure((6.4, 4.0))
    looks = pipeline_styles(_pipelines(diffs), styles)
    drawn: list[np.ndarray] = []
    for (method, tracker), look in looks.items():
        part = diffs[(diffs["method"] == method) & (diffs["tracker"] == tracker)]
        values = np.sort(part["diff_px"].to_numpy(dtype=float))
        values = values[np.isfinite(values)]
        if values.size == 0:
            continue
        drawn.append(values)
        kwargs = look.line_kwargs()
        kwargs.update(marker=None, drawstyle="steps-post")
        ax.plot(values, np.arange(1, values.size + 1) / values.size,
                label=f"{_pipeline_label(method, tracker)}: mean {values.mean():.2f} px, n={values.size}", **kwargs)
    _reference(ax, paper, vertical=True)
    everything = np.concatenate(drawn) if drawn else np.zeros(1)
    right = max(float(np.quantile(everything, ECDF_QUANTILE)), 2 * paper.mean_position_difference_px)
    ax.set_xlim(0, right * 1.05)
    ax.set_xlabel("|p_pred - p_det| (px)")
    ax.set_ylabel("fraction of matched pairs")
    ax.set_ylim(0, 1.02)
    ax.grid(True, color="#dddddd", linewidth=0.6)
    legend_right(ax, fontsize=7)
    axes_title(ax, "Distribution over all tracks")
    caption = ("Empirical distribution of the predicted-vs-detected difference over every matched pair of every track. "
               f"Linear axis up to the {100 * ECDF_QUANTILE:g}th percentile of all pairs (largest value "
               f"{float(everything.max()):.1f} px). "
               f"Dotted grey: [P]'s mean, {paper.mean_position_difference_px:g} px (reference, not measured).")
    return render(fig, "position_difference_distribution", "Estimated vs detected position: distribution", caption)


def _pipelines(diffs: pd.DataFrame) -> list[tuple[str, str]]:
    """The (detector, tracker) pairs of the table, in row order (first rows of each pair, not every row's strings)."""
    pairs = diffs[["method", "tracker"]].drop_duplicates()
    return list(zip(pairs["method"].astype(str), pairs["tracker"].astype(str), strict=True))


def _pipeline_label(method: str, tracker: str) -> str:
    return f"{method} + {tracker}"


def _reference(ax: Axes, paper: PaperReference, vertical: bool = False) -> None:
    """Draw [P]'s mean position difference as a marked reference line."""
    value = paper.mean_position_difference_px
    draw = ax.axvline if vertical else ax.axhline
    draw(value, color=REFERENCE_COLOUR, linestyle=REFERENCE_LINESTYLE, linewidth=1.2,
         label=f"[P] mean {value:g} px (reference)")
