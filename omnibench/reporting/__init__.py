"""Reporting: figures, HTML and Markdown reports, run comparison, overlay videos."""
