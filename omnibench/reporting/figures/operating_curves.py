"""Operating curves of a sweep: detection rate against FP rate and against time, and per-parameter sensitivity.

[P] Table 1 gives each method one FP rate and no detection rate beside it (the paper's
detection rates are Figs. 16 and 19, by distance): its four values are drawn as marked
vertical reference lines at those FP rates, never as measured points (``docs/sweeps.md``). Every
method of the sweep shows all its points (filled on its Pareto front, hollow off it) and its
front as a line (the linear interpolation :mod:`omnibench.sweeps.operating_points` reads).

Input: the sweep table of :func:`omnibench.sweeps.results.sweep_results` (columns in
``docs/sweeps.md``): ``method``, ``label``, ``dr``, ``dr_low``, ``dr_high``, ``fp_rate``,
``fp_rate_low``, ``fp_rate_high``, ``ms_per_frame``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from omnibench.reporting.figures.common import (
    RenderedFigure,
    error_bars,
    legend_right,
    new_figure,
    panel_grid,
    render,
    require_columns,
    slug,
)
from omnibench.reporting.figures.later import made_elsewhere
from omnibench.reporting.style import REFERENCE_COLOUR, REFERENCE_LINESTYLE, MethodStyles
from omnibench.sweeps.pareto import front, pareto_mask

SWEEP_COLUMNS = ("method", "label", "dr", "dr_low", "dr_high", "fp_rate", "fp_rate_low", "fp_rate_high",
                 "ms_per_frame")
#: The two operating-curve plots: (cost column, axis label, scale to display units, file stem, title).
_AXES = {
    "fp": ("fp_rate", "false-positive rate FP/(TP+FP) (%)", 100.0, "operating_curve_fp", "Detection rate vs FP rate"),
    "ms": ("ms_per_frame", "mean time per frame (ms)", 1.0, "operating_curve_ms", "Detection rate vs time per frame"),
}


@made_elsewhere
def operating_curve_figure(table: pd.DataFrame, styles: MethodStyles, name: str = "fp",
                           references: Sequence[tuple[str, float]] = (), run_labels: Sequence[str] = ()) -> RenderedFigure:
    """Every method's sweep points and Pareto front in (cost, detection rate).

    Parameters
    ----------
    table : DataFrame
        Sweep table(s) (columns :data:`SWEEP_COLUMNS`; with a ``run`` column when ``run_labels`` is given).
    styles : MethodStyles
        Colour and marker per method (the sweep's ``method``).
    name : {"fp", "ms"}
        The cost axis: FP rate or mean ms per frame.
    references : sequence of (str, float)
        Marked vertical reference lines (label, position in the axis' units before scaling: a
        fraction for ``fp``, ms for ``ms``), e.g. [P] Table 1's FP rates.
    run_labels : sequence of str
        Overlay several runs (``omnibench compare``): line style by run, colour by method.
    """
    require_columns(table, SWEEP_COLUMNS, "sweep table")
    cost, xlabel, scale, stem, title = _AXES[name]
    fig, ax = new_figure((6.4, 4.4))
    runs = list(run_labels) or [None]
    run_styles = ("-", "--", ":", "-.")
    for k, run in enumerate(runs):
        part = table if run is None else table[table["run"] == run]
        for method in styles.ordered(list(dict.fromkeys(part["method"]))):
            rows = part[part["method"] == method]
            st = styles[method]
            on = pareto_mask(rows[cost].to_numpy(float), rows["dr"].to_numpy(float))
            tag = method if run is None else f"{method} [{run.split(':')[0]}]"
            for mask, face in ((on, st.colour), (~on, "white")):
                pts = rows[mask]
                if pts.empty:
                    continue
                xerr = (error_bars(pts[cost] * scale, pts["fp_rate_low"] * scale, pts["fp_rate_high"] * scale)
                        if name == "fp" else None)
                ax.errorbar(pts[cost] * scale, pts["dr"], yerr=error_bars(pts["dr"], pts["dr_low"], pts["dr_high"]),
                            xerr=xerr, fmt=st.marker, color=st.colour, markerfacecolor=face, markeredgecolor=st.colour,
                            capsize=2, elinewidth=0.8, linestyle="none")
            f = front(rows, method, name)
            ax.plot(f[cost] * scale, f["dr"], color=st.colour, linestyle=run_styles[k % len(run_styles)],
                    linewidth=1.6, label=f"{tag} front")
    for k, (text, position) in enumerate(sorted(references, key=lambda r: r[1])):
        ax.axvline(position * scale, color=REFERENCE_COLOUR, linestyle=REFERENCE_LINESTYLE, linewidth=1.1)
        ax.annotate(text, (position * scale, 0.99 - 0.3 * (k % 2)), rotation=90, fontsize=7, color=REFERENCE_COLOUR,
                    ha="right", va="top", xycoords=("data", "axes fraction"))  # neighbours staggered: 5.8 and 6.2 %
    ax.set_xlabel(xlabel)
    ax.set_ylabel("detection rate (frame level, all classes)")
    ax.set_ylim(0, 1.05)
    ax.grid(True, color="#dddddd", linewidth=0.6)
    legend_right(ax)
    ax.set_title(title)
    caption = ("Sweep points of every method (filled: on its Pareto front; hollow: dominated; bars: confidence "
               "intervals) and its front (line: the linear interpolation used for the rates at given FP rates).")
    if references:
        caption += (" Grey dotted lines: [P] Table 1's FP rates (reference values; the paper gives no detection rate "
                    "beside them).")
    if run_labels:
        caption += f" Line style: run ({'; '.join(run_labels)})."
    return render(fig, stem if not run_labels else f"compare_{stem}", title, caption)


@made_elsewhere
def sensitivity_figure(sens: pd.DataFrame, param: str, styles: MethodStyles) -> RenderedFigure:
    """Detection rate, FP rate and ms per frame against the values of one swept parameter, one line per method.

    Parameters
    ----------
    sens : DataFrame
        :func:`omnibench.sweeps.sensitivity.sensitivity` of ``param`` (other parameters averaged over).
    param : str
        The parameter.
    styles : MethodStyles
        Colour and marker per method.
    """
    require_columns(sens, ("method", "value", "n_points", "dr", "fp_rate", "ms_per_frame"), "sensitivity table")
    panels = (("dr", "detection rate", 1.0), ("fp_rate", "FP rate (%)", 100.0), ("ms_per_frame", "ms per frame", 1.0))
    fig, axes = panel_grid(len(panels), width_per=3.4, height_per=2.8)
    numeric = pd.api.types.is_numeric_dtype(sens["value"])
    categories = list(dict.fromkeys(sens["value"])) if not numeric else []
    for ax, (column, ylabel, scale) in zip(axes, panels, strict=True):
        for method in styles.ordered(list(dict.fromkeys(sens["method"]))):
            part = sens[sens["method"] == method]
            x = part["value"].to_numpy(float) if numeric else np.array([categories.index(v) for v in part["value"]])
            ax.plot(x, part[column] * scale, label=method, **styles[method].line_kwargs())
        if not numeric:
            ax.set_xticks(range(len(categories)), [str(c) for c in categories], rotation=20)
        ax.set_xlabel(param)
        ax.set_ylabel(ylabel)
        ax.grid(True, color="#dddddd", linewidth=0.6)
    fig.suptitle(f"Sensitivity to {param}")
    fig.tight_layout()
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.0, 0.9), fontsize=8, borderaxespad=0.0)
    caption = (f"Mean detection rate, FP rate and time per frame of each method's points at each value of {param}; "
               "with several swept parameters the others are averaged over (each point weighs the same).")
    return render(fig, f"sensitivity_{slug(param)}", f"Sensitivity to {param}", caption)
