"""How a figure is drawn: its PNG (cropped to the drawn content) and SVG bytes, the same in every process."""

from __future__ import annotations

import io

import matplotlib
from matplotlib.backends.backend_agg import RendererAgg
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox

matplotlib.rcParams["svg.hashsalt"] = "omnibench"  # same figure, same SVG bytes (in every process that draws)

#: Dots per inch of the PNG files.
PNG_DPI = 110

def draw(fig: Figure) -> tuple[bytes, bytes]:
    """The PNG and SVG bytes of ``fig`` (:func:`omnibench.reporting.figures.common.render`): the same bytes wherever
    it is drawn (``tests/reporting/test_figure_later.py``)."""
    png, svg = io.BytesIO(), io.BytesIO()
    fig.savefig(png, format="png", dpi=PNG_DPI, bbox_inches=tight_png_box(fig), metadata={"Software": None})
    fig.savefig(svg, format="svg", bbox_inches="tight", metadata={"Date": None, "Creator": None})
    return png.getvalue(), svg.getvalue()


def tight_png_box(fig: Figure) -> Bbox:
    """The box (inches) that ``savefig(format="png", dpi=PNG_DPI, bbox_inches="tight")`` crops ``fig`` to.

    ``bbox_inches="tight"`` lays the figure out twice before drawing it (a draw with rendering
    switched off, then the tight box); one layout pass with an Agg renderer at the PNG's resolution
    gives the same box, padded by ``savefig.pad_inches``, so the PNG is drawn after a single pass.
    """
    dpi = fig.dpi
    try:
        fig.dpi = PNG_DPI
        width, height = fig.bbox.size
        box = fig.get_tightbbox(RendererAgg(int(width), int(height), PNG_DPI))
    finally:
        fig.dpi = dpi
    pad = matplotlib.rcParams["savefig.pad_inches"]
    return box.padded(pad, pad)
