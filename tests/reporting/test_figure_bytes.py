"""Every report figure is written as matplotlib's own tight save would write it, byte for byte.

``figures.common.render`` crops the PNG to ``tight_png_box`` (one layout pass) instead of asking
``savefig`` for ``bbox_inches="tight"`` (two passes before the draw); this compares the two on every
figure of a real report, and the SVG with matplotlib's tight SVG.
"""

from __future__ import annotations

import importlib
import io
import pkgutil

import pytest

import omnibench.reporting.figures as figure_package
from omnibench.reporting.assemble import assemble
from omnibench.reporting.figures import common
from omnibench.rundir import RunDirectory


@pytest.fixture
def drawn(scene_run, monkeypatch):
    """``(name, figure, rendered)`` of every figure of the scene run's report."""
    out = []
    original = common.render

    def keep(fig, name, title, caption):
        rendered = original(fig, name, title, caption)
        out.append((name, fig, rendered))
        return rendered

    for info in pkgutil.iter_modules(figure_package.__path__):
        module = importlib.import_module(f"{figure_package.__name__}.{info.name}")
        if module is not common and getattr(module, "render", None) is original:
            monkeypatch.setattr(module, "render", keep)
    assemble(RunDirectory(scene_run), with_strip=False)
    return out


def _tight(fig, fmt: str) -> bytes:
    buffer = io.BytesIO()
    if fmt == "png":
        fig.savefig(buffer, format="png", dpi=common.PNG_DPI, bbox_inches="tight", metadata={"Software": None})
    else:
        fig.savefig(buffer, format="svg", bbox_inches="tight", metadata={"Date": None, "Creator": None})
    return buffer.getvalue()


def test_the_report_draws_its_figures(drawn):
    names = [name for name, _, _ in drawn]
    assert {"detection_rate_proposed", "detection_rate_all_methods", "false_positive_rate",
            "position_difference_examples", "position_difference_distribution", "timing_by_stage"} <= set(names)


def test_png_and_svg_equal_matplotlibs_tight_save(drawn):
    for name, fig, rendered in drawn:
        assert rendered.png == _tight(fig, "png"), name
        assert rendered.svg == _tight(fig, "svg"), name

