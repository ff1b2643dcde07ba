"""Strings from configs and data are escaped: a clip named <script>alert(1)</script> stays text."""

from __future__ import annotations

import pandas as pd

from omnibench.reporting.content import TableBlock
from omnibench.reporting.html_page import CSP, table_html
from omnibench.reporting.markdown import table_markdown
from omnibench.reporting.report import build_report

PAYLOAD = "<script>alert(1)</script>"


def test_clip_named_script_is_escaped_in_the_report(xss_run):
    run_dir = xss_run
    build_report(run_dir)
    html = (run_dir / "report.html").read_text(encoding="utf-8")
    assert PAYLOAD in (run_dir / "manifest.json").read_text()  # the clip really is called that
    assert "<script" not in html
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert CSP in html.replace("&#x27;", "'")
    md = (run_dir / "summary.md").read_text(encoding="utf-8")
    assert PAYLOAD not in md and "&lt;script&gt;" in md


def test_table_cells_headers_and_ids_are_escaped():
    block = TableBlock('t" onmouseover="x', "<b>title</b>", pd.DataFrame({"<i>col</i>": ["<img src=x onerror=alert(1)>"],
                                                                          "n|m": ["a|b\nc"]}))
    html = table_html(block)
    assert "<img" not in html and "<i>" not in html and "<b>" not in html and 'onmouseover="x' not in html
    md = table_markdown(block)
    assert "<img" not in md and "a\\|b c" in md and "n\\|m" in md
