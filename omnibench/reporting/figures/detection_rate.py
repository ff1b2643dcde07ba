"""Detection rate against ground distance: the analogues of [P] Fig. 16 and Fig. 19.

[P] Fig. 16 plots, for the proposed method, the detection rate of each class
(vehicle, pedestrian, cyclist, wheelchair) against the distance from the camera; Fig. 19
compares the methods. The paper gives no numbers for either, only "very high detection
rates at distances within 25 m" (Sec. V-B), which is drawn as a marked reference line,
never as data. Bins and the rate definition are reconstructions (``docs/metrics.md``,
``docs/reconstructions.md#distance-bins``, ``docs/reconstructions.md#frame-and-object-level``, RECON).

Input table (tidy, one row per method x class x distance bin):

========== ======================================================
column     meaning
========== ======================================================
method     detector label
cls        canonical class
bin_lo_m   lower edge of the distance bin, metres
bin_hi_m   upper edge, metres
rate       detection rate in [0, 1] (NaN when the bin is empty)
ci_lo      lower confidence bound of ``rate`` (NaN when unknown)
ci_hi      upper confidence bound
n          ground-truth instances (or objects) in the bin
========== ======================================================
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from matplotlib.axes import Axes

from omnibench.reporting.figures.common import (
    CLASS_LINESTYLES,
    CLASS_MARKERS,
    RenderedFigure,
    axes_title,
    class_order,
    error_bars,
    new_figure,
    panel_grid,
    render,
    require_columns,
    slug,
)
from omnibench.reporting.figures.later import made_elsewhere
from omnibench.reporting.reference import PaperReference
from omnibench.reporting.style import REFERENCE_COLOUR, REFERENCE_LINESTYLE, MethodStyles

DR_COLUMNS = ("method", "cls", "bin_lo_m", "bin_hi_m", "rate", "ci_lo", "ci_hi", "n")
#: Most methods drawn in full in the all-methods figure (more are drawn faint).
HIGHLIGHTED = 4
#: Opacity of the faint lines.
FAINT_ALPHA = 0.35


@made_elsewhere
def detection_rate_one_method(dr: pd.DataFrame, method: str, styles: MethodStyles, paper: PaperReference,
                              level: str = "instance", edges: Sequence[float] | None = None) -> RenderedFigure:
    """[P] Fig. 16 analogue: detection rate vs distance per class for one method, with CI bars.

    Parameters
    ----------
    dr : DataFrame
        Tidy detection rates (columns :data:`DR_COLUMNS`).
    method : str
        The method to plot.
    styles : MethodStyles
        Report-wide method styles (the method's colour is used for every class).
    paper : PaperReference
        Supplies the qualitative "within 25 m" reference line.
    level : str
        ``instance`` (per frame) or ``object`` rates, named in the caption.
    edges : sequence of float, optional
        All bin edges of the evaluation (the x axis spans them even where bins are empty).
    """
    require_columns(dr, DR_COLUMNS, "detection-rate table")
    rows = dr[dr["method"] == method]
    classes = class_order(rows["cls"])
    colour = styles[method].colour
    fig, ax = new_figure((6.4, 4.2))
    offsets = _dodge(len(classes), _bin_width(rows))
    for cls, dx in zip(classes, offsets, strict=True):
        part = rows[rows["cls"] == cls].sort_values("bin_lo_m")
        x = (part["bin_lo_m"] + part["bin_hi_m"]) / 2 + dx
        ax.errorbar(x, part["rate"], yerr=error_bars(part["rate"], part["ci_lo"], part["ci_hi"]), capsize=3,
                    color=colour, marker=CLASS_MARKERS.get(cls, "x"), linestyle=CLASS_LINESTYLES.get(cls, "-"),
                    markerfacecolor="white", markeredgecolor=colour, linewidth=1.5, label=cls)
    _paper_line(ax, paper)
    _axes_labels(ax, rows, edges)
    axes_title(ax, f"Detection rate by distance: {method} ({level} level)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    caption = (f"Analogue of [P] Fig. 16 for {method} ({level}-level rates, bars: confidence intervals). "
               f"Distance bins and the rate definition are reconstructions (RECON, docs/metrics.md). "
               f"The dotted grey line marks the paper's qualitative statement (reference, not a measurement).")
    return render(fig, f"detection_rate_{slug(method)}", f"Detection rate vs distance: {method}", caption)


@made_elsewhere
def detection_rate_all_methods(dr: pd.DataFrame, styles: MethodStyles, paper: PaperReference,
                               level: str = "instance", edges: Sequence[float] | None = None) -> RenderedFigure:
    """[P] Fig. 19 analogue: detection rate vs distance, every method, one panel per class.

    The methods of [P] (``proposed``, Con1-Con3; without them the first :data:`HIGHLIGHTED`
    methods in style order) are drawn in full with their interval bars; the others as faint
    lines without bars, so seven methods stay readable. Panels sit two per row and the legend
    to the right of them (``docs/report.md``, Figures).

    Parameters
    ----------
    dr : DataFrame
        Tidy detection rates (columns :data:`DR_COLUMNS`).
    styles : MethodStyles
        Report-wide method styles.
    paper : PaperReference
        Supplies the qualitative "within 25 m" reference line.
    level : str
        ``instance`` or ``object``, named in the title and caption.
    edges : sequence of float, optional
        All bin edges of the evaluation (the x axis spans them even where bins are empty).
    """
    require_columns(dr, DR_COLUMNS, "detection-rate table")
    classes = class_order(dr["cls"])
    methods = styles.ordered(list(dict.fromkeys(dr["method"])))
    bold = highlighted(methods, styles)
    fig, axes = panel_grid(len(classes), width_per=5.0, height_per=3.3, max_cols=2)
    offsets = dict(zip(bold, _dodge(len(bold), _bin_width(dr)), strict=True))
    for ax, cls in zip(axes, classes, strict=False):
        for method in [m for m in methods if m not in bold] + bold:  # faint lines underneath
            part = dr[(dr["cls"] == cls) & (dr["method"] == method)].sort_values("bin_lo_m")
            if part.empty:
                continue
            x = (part["bin_lo_m"] + part["bin_hi_m"]) / 2
            kwargs = styles[method].line_kwargs()
            if method in bold:
                ax.errorbar(x + offsets[method], part["rate"],
                            yerr=error_bars(part["rate"], part["ci_lo"], part["ci_hi"]), capsize=2, label=method,
                            zorder=3, **kwargs)
            else:
                kwargs.update(alpha=FAINT_ALPHA, linewidth=1.0, markersize=4)
                ax.plot(x, part["rate"], label=f"{method} (no bars)", zorder=2, **kwargs)
        _paper_line(ax, paper)
        _axes_labels(ax, dr, edges)
        axes_title(ax, cls)
    fig.suptitle(f"Detection rate by distance, all methods ({level} level)")
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    handles, labels = _legend_entries(axes, bold)
    fig.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.0, 0.93), fontsize=8, borderaxespad=0.0)
    faint = [m for m in methods if m not in bold]
    caption = (f"Analogue of [P] Fig. 19, one panel per class ({level}-level rates, bars: confidence intervals"
               + (f" of {', '.join(bold)}; {', '.join(faint)} drawn faint without bars, their intervals are in the "
                  "table below" if faint else "") + "). "
               f"The dotted grey line marks the paper's qualitative 'very high within "
               f"{paper.detection_rate_within_m:g} m' (reference, not a measurement).")
    return render(fig, "detection_rate_all_methods", "Detection rate vs distance: all methods", caption)


def highlighted(methods: Sequence[str], styles: MethodStyles) -> list[str]:
    """The methods drawn in full: [P]'s methods present, else the first :data:`HIGHLIGHTED` (style order)."""
    if len(methods) <= HIGHLIGHTED:
        return list(methods)
    paper = [m for m in methods if m in styles.paper]
    return paper or list(methods[:HIGHLIGHTED])


def _legend_entries(axes: Sequence[Axes], first: Sequence[str]) -> tuple[list, list[str]]:
    """Every labelled line of every panel once: ``first`` (in that order), the other methods, [P]'s reference last.

    A method missing from the first panel still gets its entry.
    """
    entries: dict[str, object] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            entries.setdefault(label, handle)
    reference = [lab for lab in entries if lab.startswith("[P]")]
    labels = [lab for lab in first if lab in entries]
    labels += [lab for lab in entries if lab not in labels and lab not in reference] + reference
    return [entries[lab] for lab in labels], labels


def _paper_line(ax: Axes, paper: PaperReference) -> None:
    ax.axvline(paper.detection_rate_within_m, color=REFERENCE_COLOUR, linestyle=REFERENCE_LINESTYLE, linewidth=1.2,
               label=f"[P] reference: {paper.detection_rate_qualitative.split(';')[0]}")


def _axes_labels(ax: Axes, rows: pd.DataFrame, edges: Sequence[float] | None) -> None:
    edges = sorted(set(edges or ()) | set(rows["bin_lo_m"]) | set(rows["bin_hi_m"]))
    if edges:
        ax.set_xticks(edges)
        ax.set_xlim(edges[0], edges[-1])
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("distance from camera (m)")
    ax.set_ylabel("detection rate")
    ax.grid(True, color="#dddddd", linewidth=0.6)


def _bin_width(rows: pd.DataFrame) -> float:
    widths = (rows["bin_hi_m"] - rows["bin_lo_m"]).to_numpy(dtype=float)
    return float(np.nanmin(widths)) if widths.size else 1.0


def _dodge(n: int, bin_width: float) -> list[float]:
    """Small x offsets so that the CI bars of several curves in one bin do not overlap."""
    if n <= 1:
        return [0.0] * n
    span = 0.3 * bin_width
    return list(np.linspace(-span / 2, span / 2, n))

