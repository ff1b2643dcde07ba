"""How a figure is drawn: its PNG (cropped to the drawn content) and SVG bytes, the same in every process."""

from __future__ import annotations

import io

import matplotlib
from matplotlib.backends.backend_agg import RendererAgg
from matplotlib.backends.backend_svg import RendererSVG
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox

matplotlib.rcParams["svg.hashsalt"] = "omnibench"  # same figure, same SVG bytes (in every process that draws)

#: Dots per inch of the PNG files.
PNG_DPI = 110

def draw(fig: Figure) -> tuple[bytes, bytes]:
    """The PNG and SVG bytes of ``fig`` (:func:`omnibench.reporting.figures.common.render`): the same bytes wherever
    it is drawn (``tests/reporting/test_figure_later.py``), each cropped to a box measured in one layout pass
    (:func:`tight_png_box`, :func:`tight_svg_box`; ``tests/reporting/test_figure_bytes.py``)."""
    png, svg = io.BytesIO(), io.BytesIO()
    fig.savefig(png, format="png", dpi=PNG_DPI, bbox_inches=tight_png_box(fig), metadata={"Software": None})
    # dpi=72: the resolution the SVG canvas lays the figure out at, as its tight save does before cropping
    fig.savefig(svg, format="svg", dpi=72, bbox_inches=tight_svg_box(fig), metadata={"Date": None, "Creator": None})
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
        box = fig.get_tightbbox(RendererAgg(int(width), int(height), PNG_DPI))  # type: ignore[no-untyped-call]
    finally:
        fig.dpi = dpi
    pad = matplotlib.rcParams["savefig.pad_inches"]
    return box.padded(pad, pad)


def tight_svg_box(fig: Figure) -> Bbox:
    """The box (inches) that ``savefig(format="svg", bbox_inches="tight")`` crops ``fig`` to.

    As :func:`tight_png_box`, one layout pass instead of two: the SVG renderer (72 dots per inch, its images at
    the figure's resolution) measures the figure's content, padded by ``savefig.pad_inches``.
    """
    dpi = fig.dpi
    try:
        fig.dpi = 72
        width, height = fig.get_size_inches()
        box = fig.get_tightbbox(RendererSVG(width * 72, height * 72, io.StringIO(), image_dpi=dpi))  # type: ignore[no-untyped-call]
    finally:
        fig.dpi = dpi
    pad = matplotlib.rcParams["savefig.pad_inches"]
    return box.padded(pad, pad)
