"""What every figure shares: the rendered figure value, column checks, class order.

A figure function takes tidy DataFrames (one row per observation, columns documented
on the function) and returns a :class:`RenderedFigure` holding the PNG and SVG bytes,
so the same figure can be written to ``figures/`` and embedded in ``report.html``. A report
has its figures made by other processes while it assembles the rest (:mod:`.later`).
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Literal

import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from omnibench import storage
from omnibench.clips.model import CANONICAL_CLASSES
from omnibench.errors import OmnibenchError
from omnibench.reporting.figures.drawing import PNG_DPI, draw, tight_png_box

# Figures are ``Figure`` objects, never pyplot's: the library leaves the backend of its host (a notebook
# kernel, a GUI) as it is, and saving a figure needs no backend. How they are drawn (PNG_DPI, the SVG's
# hash salt) is :mod:`.drawing`'s.
#: Markers and line styles of the classes in single-method figures (greyscale-readable).
CLASS_MARKERS = {"vehicle": "s", "pedestrian": "o", "cyclist": "^", "wheelchair": "D", "other": "x"}
CLASS_LINESTYLES = {"vehicle": "-", "pedestrian": "--", "cyclist": "-.", "wheelchair": ":", "other": (0, (1, 1))}


@dataclass(frozen=True)
class RenderedFigure:
    """A finished figure in both file formats.

    Parameters
    ----------
    name : str
        File stem (``detection_rate_proposed``), safe for file names.
    title : str
        Heading used in the reports.
    caption : str
        What the figure shows and which [P] figure it corresponds to.
    png : bytes
        PNG image.
    svg : bytes
        SVG image.
    """

    name: str
    title: str
    caption: str
    png: bytes
    svg: bytes

    def save(self, folder: str | Path) -> tuple[Path, Path]:
        """Write ``<name>.png`` and ``<name>.svg`` atomically into ``folder``."""
        folder = Path(folder)
        return (storage.write_bytes(folder / f"{self.name}.png", self.png),
                storage.write_bytes(folder / f"{self.name}.svg", self.svg))

    def renamed(self, name: str, title: str) -> RenderedFigure:
        """The same figure under another file stem and title."""
        return replace(self, name=name, title=title)


def new_figure(figsize: tuple[float, float]) -> tuple[Figure, Axes]:
    """A figure of ``figsize`` inches with one axes, outside pyplot (no backend, nothing to close)."""
    fig = Figure(figsize=figsize)
    return fig, fig.subplots()


def render(fig: Figure, name: str, title: str, caption: str) -> RenderedFigure:
    """Rasterise and vectorise a matplotlib figure, each cropped to its drawn content.

    The PNG and SVG are cropped to :func:`tight_png_box` and :func:`~.drawing.tight_svg_box`: the bytes of
    ``savefig(bbox_inches="tight")`` without its extra layout pass (``tests/reporting/test_figure_bytes.py``).
    """
    png, svg = draw(fig)
    return RenderedFigure(name=name, title=title, caption=caption, png=png, svg=svg)


def require_columns(df: pd.DataFrame, columns: Iterable[str], what: str) -> None:
    """Raise :class:`OmnibenchError` naming the missing columns of a tidy table."""
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise OmnibenchError(what, f"table lacks column(s) {', '.join(missing)}")


def class_order(classes: Iterable[str]) -> list[str]:
    """Classes in canonical order (:data:`CANONICAL_CLASSES`), unknown ones after, sorted."""
    present = list(dict.fromkeys(classes))
    known = [c for c in CANONICAL_CLASSES if c in present]
    return known + sorted(c for c in present if c not in CANONICAL_CLASSES)


def panel_grid(n: int, width_per: float = 3.6, height_per: float = 3.0,
               max_cols: int = 4) -> tuple[Figure, Sequence[Axes]]:
    """A figure with ``n`` panels (up to ``max_cols`` per row), extra panels hidden."""
    cols = min(max(n, 1), max_cols)
    rows = -(-max(n, 1) // cols)
    fig = Figure(figsize=(width_per * cols, height_per * rows))
    axes = fig.subplots(rows, cols, squeeze=False)
    flat = list(axes.ravel())
    for ax in flat[n:]:
        ax.set_visible(False)
    return fig, flat[:max(n, 1)]


def error_bars(values: pd.Series, lo: pd.Series, hi: pd.Series) -> list[list[float]]:
    """Asymmetric ``yerr`` from interval bounds; NaN (no bar, no cap) where the interval is missing.

    A zero-length bar would draw a cap on the point and read as a zero-width interval
    (too few units give none, ``docs/metrics.md``).
    """
    missing = lo.isna() | hi.isna()
    lower = (values - lo).clip(lower=0).mask(missing)
    upper = (hi - values).clip(lower=0).mask(missing)
    return [lower.tolist(), upper.tolist()]


def slug(text: str) -> str:
    """A file-name-safe version of a label (ASCII letters, digits, ``-``, ``_``).

    Labels that needed changing get a short hash of the original, so two labels never
    share a file name.
    """
    safe = "".join(ch if (ch.isascii() and ch.isalnum()) or ch in "-_" else "_" for ch in text)[:60]
    if safe == text and safe:
        return safe
    return f"{safe}-{hashlib.sha1(text.encode()).hexdigest()[:6]}"


def axes_title(ax: Axes, text: str, *, loc: Literal["left", "center", "right"] | None = None,
               fontsize: float | None = None) -> None:
    """Title ``ax`` at the top of its axes, the place matplotlib finds for it when no tick labels or axis label sit
    above the axes (none do in the report's figures): given, it is not looked for again at every layout pass
    (the same files, fewer text layouts; ``tests/reporting/test_figure_bytes.py``)."""
    if fontsize is None:
        ax.set_title(text, loc=loc, y=1.0)
    else:
        ax.set_title(text, loc=loc, y=1.0, fontsize=fontsize)


def legend_right(ax: Axes, fontsize: float = 8, **kwargs: object) -> None:
    """The legend of ``ax`` to the right of its axes, outside them (never over data or an axis label)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=fontsize, **kwargs)


__all__ = ["PNG_DPI", "RenderedFigure", "axes_title", "class_order", "draw", "error_bars", "legend_right", "new_figure",
           "panel_grid", "render", "require_columns", "slug", "tight_png_box"]
