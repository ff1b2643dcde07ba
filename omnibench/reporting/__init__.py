"""Reporting: figures, HTML and Markdown reports, run comparison, overlay videos."""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.reporting.compare import compare_runs as compare_runs
    from omnibench.reporting.compare import write_comparison as write_comparison
    from omnibench.reporting.reference import load_paper_reference as load_paper_reference
    from omnibench.reporting.render import load_overlay_tables as load_overlay_tables
    from omnibench.reporting.render import render_strip as render_strip
    from omnibench.reporting.render import render_video as render_video
    from omnibench.reporting.report import build_report as build_report
else:
    __all__, __getattr__, __dir__ = attach(
        __name__, report="build_report", compare="compare_runs write_comparison",
        render="render_video render_strip load_overlay_tables", reference="load_paper_reference")
