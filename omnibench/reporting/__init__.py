"""Reporting: figures, HTML and Markdown reports, run comparison, overlay videos."""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(
    __name__, report="build_report", compare="compare_runs write_comparison",
    render="render_video render_strip load_overlay_tables", reference="load_paper_reference")
