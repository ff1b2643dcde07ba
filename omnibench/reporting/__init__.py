"""Reporting: figures, HTML and Markdown reports, run comparison, overlay videos.

The names below are the package's public face (imported from their modules on first use).
"""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(__name__, {
    "build_report": "report",
    "compare_runs": "compare",
    "write_comparison": "compare",
    "render_video": "render",
    "render_strip": "render",
    "load_overlay_tables": "render",
    "load_paper_reference": "reference",
})
