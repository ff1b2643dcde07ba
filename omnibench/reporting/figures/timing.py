"""Per-frame processing time per method, stacked by stage, against [P]'s 28 ms/frame.

[P] Sec. V-B reports an average of 28 ms/frame for detection and tracking on 640x480
images with a 3.40 GHz Core i7 (Sec. V-A); the line is drawn as a reference for a
different machine and image size, never as a measurement (``docs/metrics.md``,
``timing``).

Input table (tidy, one row per method x stage):

============ =====================================================
column       meaning
============ =====================================================
method       pipeline label (detector, or ``detector + tracker``)
stage        stage name (``gamma``, ``erp``, ``background`` ...)
ms_per_frame mean wall time of the stage per frame, milliseconds
============ =====================================================
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from omnibench.reporting.figures.common import RenderedFigure, axes_title, new_figure, render, require_columns
from omnibench.reporting.figures.later import made_elsewhere
from omnibench.reporting.reference import PaperReference
from omnibench.reporting.style import REFERENCE_COLOUR, REFERENCE_LINESTYLE, MethodStyles

TIMING_COLUMNS = ("method", "stage", "ms_per_frame")
#: Stage order of the pipeline ([P] Fig. 6); unknown stages follow, sorted.
STAGE_ORDER = ("read", "gamma", "erp", "resize", "grayscale", "background", "morphology", "contours", "tracking")
#: One colour per stage of :data:`STAGE_ORDER` (Paul Tol's muted scheme, colour-blind safe; neighbours differ in
#: lightness too); unknown stages take :data:`_EXTRA_COLOURS` in turn.
STAGE_COLOURS = {"read": "#DDDDDD", "gamma": "#88CCEE", "erp": "#332288", "resize": "#44AA99",
                 "grayscale": "#DDCC77", "background": "#117733", "morphology": "#CC6677", "contours": "#999933",
                 "tracking": "#882255"}
_EXTRA_COLOURS = ("#AA4499", "#6699CC", "#EE8866", "#000000")


def stage_order(stages: pd.Series) -> list[str]:
    """Stages in pipeline order, unknown ones after, sorted."""
    present = set(stages)
    return [s for s in STAGE_ORDER if s in present] + sorted(present - set(STAGE_ORDER))


def stage_colour(stage: str, stages: list[str]) -> str:
    """The colour of ``stage``: its own (:data:`STAGE_COLOURS`), else the next extra colour among ``stages``."""
    if stage in STAGE_COLOURS:
        return STAGE_COLOURS[stage]
    unknown = [s for s in stages if s not in STAGE_COLOURS]
    return _EXTRA_COLOURS[unknown.index(stage) % len(_EXTRA_COLOURS)]


@made_elsewhere
def timing_figure(timing: pd.DataFrame, paper: PaperReference, cpu_model: str = "",
                  image_sizes: dict[str, tuple[int, int]] | None = None,
                  styles: MethodStyles | None = None, detector_of: dict[str, str] | None = None) -> RenderedFigure:
    """Stacked bars of the mean per-frame time of every stage, one bar per pipeline.

    Parameters
    ----------
    timing : DataFrame
        Tidy stage times (columns :data:`TIMING_COLUMNS`).
    paper : PaperReference
        Supplies the 28 ms/frame line and its machine and image size.
    cpu_model : str
        This run's CPU, named in the caption.
    image_sizes : dict of str to (int, int), optional
        Processing size per pipeline, written under its bar.
    styles : MethodStyles, optional
        Report-wide method styles: each bar's label takes its detector's colour.
    detector_of : dict of str to str, optional
        Pipeline label -> detector label (default: the pipeline label itself).
    """
    require_columns(timing, TIMING_COLUMNS, "timing table")
    methods = list(dict.fromkeys(timing["method"]))
    stages = stage_order(timing["stage"])
    table = timing.pivot_table(index="method", columns="stage", values="ms_per_frame", aggfunc="sum").reindex(
        index=methods, columns=stages).fillna(0.0)
    fig, ax = new_figure((max(5.0, 1.1 * len(methods) + 3), 4.2))
    x = np.arange(len(methods))
    bottom = np.zeros(len(methods))
    for stage in stages:
        values = table[stage].to_numpy(dtype=float)
        ax.bar(x, values, 0.6, bottom=bottom, label=stage, color=stage_colour(stage, stages), edgecolor="white",
               linewidth=0.6)
        bottom += values
    for xi, total in zip(x, bottom, strict=True):
        ax.text(xi, total, f"{total:.1f}", ha="center", va="bottom", fontsize=8)
    w, h = paper.image_size
    ax.axhline(paper.ms_per_frame, color=REFERENCE_COLOUR, linestyle=REFERENCE_LINESTYLE, linewidth=1.4,
               label=f"[P] {paper.ms_per_frame:g} ms/frame, {w}x{h}, {paper.machine.split(',')[0]} (reference)")
    names = [m if not image_sizes or m not in image_sizes else f"{m}\n{image_sizes[m][0]}x{image_sizes[m][1]}"
             for m in methods]
    ax.set_xticks(x, names, rotation=15, ha="right", fontsize=8)
    if styles is not None:
        for tick, method in zip(ax.get_xticklabels(), methods, strict=True):
            detector = (detector_of or {}).get(method, method)
            if detector in styles.labels:
                tick.set_color(styles[detector].colour)
    ax.set_ylabel("mean time per frame (ms)")
    ax.set_ylim(0, max(float(bottom.max(initial=0.0)), paper.ms_per_frame) * 1.2)
    ax.grid(True, axis="y", color="#dddddd", linewidth=0.6)
    handles, labels = ax.get_legend_handles_labels()
    ax.legend(handles[::-1], labels[::-1], fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              borderaxespad=0.0)  # top stage first, as stacked
    axes_title(ax, "Per-frame time by stage")
    caption = (f"Mean wall time per frame, stacked by stage{f' on {cpu_model}' if cpu_model else ''}. "
               f"The dotted grey line is [P]'s reported {paper.ms_per_frame:g} ms/frame at {w}x{h} on a "
               f"{paper.machine} ({paper.section('processing_time_ms_per_frame')}): another machine and image size, "
               "shown for reference only.")
    return render(fig, "timing_by_stage", "Per-frame time by stage", caption)
