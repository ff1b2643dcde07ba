"""False-positive rates: the analogue of [P] Table 1, with the paper's column beside ours.

[P] Table 1 (Sec. V-C) gives one false-positive rate per method without a definition;
the harness uses ``FP / (TP + FP)`` (``docs/reconstructions.md#false-positive-rate``,
RECON). The paper's values sit in their own, marked column and as hatched grey bars.

Input table (tidy, one row per method):

============= ===================================================
column        meaning
============= ===================================================
method        detector label
fp_rate       FP / (TP + FP) in [0, 1] (NaN without detections)
ci_lo, ci_hi  confidence bounds of ``fp_rate`` (NaN when unknown)
fp            false-positive detections
tp            true-positive detections
fp_per_frame  false positives per scored frame
============= ===================================================
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from omnibench.reporting.figures.common import (
    RenderedFigure,
    axes_title,
    legend_right,
    new_figure,
    render,
    require_columns,
)
from omnibench.reporting.figures.later import made_elsewhere
from omnibench.reporting.reference import PaperReference, paper_method_key, paper_method_label
from omnibench.reporting.style import REFERENCE_COLOUR, MethodStyles

FP_COLUMNS = ("method", "fp_rate", "ci_lo", "ci_hi", "fp", "tp", "fp_per_frame")
#: Heading of the paper's column: says where the numbers come from.
PAPER_COLUMN = "[P] Table 1, reference (%)"


def false_positive_table(fp: pd.DataFrame, components: Mapping[str, str], paper: PaperReference,
                         styles: MethodStyles) -> pd.DataFrame:
    """The FP table for display: one row per method, ours first, the paper's column last.

    Parameters
    ----------
    fp : DataFrame
        Tidy FP rates (columns :data:`FP_COLUMNS`).
    components : mapping of str to str
        Method label -> registered detector name (decides the paper method it reproduces).
    paper : PaperReference
        Table 1 values.
    styles : MethodStyles
        Gives the row order (paper's methods first).

    Returns
    -------
    DataFrame
        Columns ``method``, ``paper method``, ``FP rate (%)``, ``CI (%)``, ``FP``, ``TP``,
        ``FP / frame``, ``duplicates`` and ``one-to-one FP rate (%)`` (when the tidy frame has
        them: detections on an already matched object, and the strict rate counting them as
        false) and :data:`PAPER_COLUMN` (empty for methods the paper lacks). ``CI (%)`` reads
        ``none (n = k frame blocks)`` when too few blocks of 1 s with detections give no interval.
    """
    require_columns(fp, FP_COLUMNS, "false-positive table")
    rows = []
    for method in styles.ordered(list(dict.fromkeys(fp["method"]))):
        r = fp[fp["method"] == method].iloc[0]
        key = paper_method_key(components.get(method, method))
        rows.append({
            "method": method,
            "paper method": paper_method_label(key) if key else "",
            "FP rate (%)": _pct(r["fp_rate"]),
            "CI (%)": _interval(r["ci_lo"], r["ci_hi"], r["units"] if "units" in fp.columns else None),
            "FP": _int(r["fp"]),
            "TP": _int(r["tp"]),
            "FP / frame": "" if pd.isna(r["fp_per_frame"]) else f"{float(r['fp_per_frame']):.3f}",
            "duplicates": _int(r["duplicates"]) if "duplicates" in r else "",
            "one-to-one FP rate (%)": _pct(r["fp_rate_one_to_one"]) if "fp_rate_one_to_one" in r else "",
            PAPER_COLUMN: f"{paper.fp_rate_percent[key]:.1f}" if key else "",
        })
    return pd.DataFrame(rows, columns=["method", "paper method", "FP rate (%)", "CI (%)", "FP", "TP", "FP / frame",
                                       "duplicates", "one-to-one FP rate (%)", PAPER_COLUMN])


@made_elsewhere
def false_positive_figure(fp: pd.DataFrame, components: Mapping[str, str], paper: PaperReference,
                          styles: MethodStyles) -> RenderedFigure:
    """Bars of our FP rate per method (CI bars) beside hatched grey bars of [P] Table 1.

    Parameters are those of :func:`false_positive_table`.
    """
    require_columns(fp, FP_COLUMNS, "false-positive table")
    methods = styles.ordered(list(dict.fromkeys(fp["method"])))
    fig, ax = new_figure((max(4.5, 1.3 * len(methods) + 2), 3.8))
    x = np.arange(len(methods))
    width = 0.38
    paper_drawn = False
    for i, method in enumerate(methods):
        r = fp[fp["method"] == method].iloc[0]
        st = styles[method]
        rate = 100 * float(r["fp_rate"]) if pd.notna(r["fp_rate"]) else np.nan
        interval = pd.notna(r["ci_lo"]) and pd.notna(r["ci_hi"])  # none: no bar (not a zero-width one)
        yerr = [[max(rate - 100 * float(r["ci_lo"]), 0.0)], [max(100 * float(r["ci_hi"]) - rate, 0.0)]] if interval \
            else None
        ax.bar(x[i] - width / 2, rate, width, color=st.colour, edgecolor="black", hatch=st.hatch, yerr=yerr,
               capsize=3)
        key = paper_method_key(components.get(method, method))
        if key:
            ax.bar(x[i] + width / 2, paper.fp_rate_percent[key], width, color="white", edgecolor=REFERENCE_COLOUR,
                   hatch="///", label=None if paper_drawn else "[P] Table 1 (reference)")
            paper_drawn = True
    ax.set_xticks(x, methods, rotation=20, ha="right")
    ax.set_ylabel("false-positive rate FP/(TP+FP) (%)")
    ax.grid(True, axis="y", color="#dddddd", linewidth=0.6)
    if paper_drawn:
        legend_right(ax)
    axes_title(ax, "False-positive rate per method")
    caption = ("Analogue of [P] Table 1: our FP/(TP+FP) per method (bars: confidence intervals) and, hatched grey, "
               f"the paper's reported values ({paper.fp_section}); the FP-rate denominator is a reconstruction (RECON).")
    return render(fig, "false_positive_rate", "False-positive rate per method", caption)


def _pct(value: float) -> str:
    return "" if pd.isna(value) else f"{100 * float(value):.1f}"


def _interval(lo: float, hi: float, units: float | None = None) -> str:
    """``lo to hi`` in percent; without an interval, its number of units (1 s frame blocks) when known (too few: none)."""
    if pd.isna(lo) or pd.isna(hi):
        if units is None or pd.isna(units) or units <= 0:
            return ""
        return f"none (n = {int(units)} frame block{'' if int(units) == 1 else 's'})"
    return f"{100 * float(lo):.1f} to {100 * float(hi):.1f}"


def _int(value: float) -> str:
    return "" if pd.isna(value) else str(int(value))
