"""The report's first screen in a real browser: the per-method table and the verdict badges come first, the badges
are coloured, and every link of the table of contents lands on an element of the page (docs/report.md)."""

from __future__ import annotations

import json
import shutil

import pytest

from omnibench.reporting.report import build_report
from tests.browser.chromium import probe, probe_copy

pytestmark = [pytest.mark.browser, pytest.mark.slow]

FIRST_SCREEN_PROBE = """
window.addEventListener("load", () => {
  const blocks = Array.from(document.body.children).filter(e => e.id).map(e => e.id);
  const top = id => { const e = document.getElementById(id); return e ? e.getBoundingClientRect().top : null; };
  const badges = Array.from(document.querySelectorAll("#verdicts .badge")).map(b => ({
    text: b.textContent, cls: b.className, colour: getComputedStyle(b).backgroundColor}));
  const links = Array.from(document.querySelectorAll("nav#contents a")).map(a => a.getAttribute("href"));
  const missing = links.filter(h => !h.startsWith("#") || !document.getElementById(h.slice(1)));
  const rows = Array.from(document.querySelectorAll("#overview tbody tr td:first-child")).map(td => td.textContent);
  report({blocks: blocks, overviewTop: top("overview"), verdictsTop: top("verdicts"), contentsTop: top("contents"),
          badges: badges, links: links.length, missing: missing, rows: rows, height: window.innerHeight});
});
"""


def test_the_first_screen_leads_with_the_results_and_coloured_verdicts(chromium, scene_run, tmp_path):
    folder = tmp_path / "run"
    shutil.copytree(scene_run, folder)
    build_report(folder, ["html"])
    found = probe(chromium, probe_copy(folder / "report.html", FIRST_SCREEN_PROBE, "first-probe.html"),
                  tmp_path / "profile")
    assert found["blocks"][:3] == ["overview", "verdicts", "contents"], found["blocks"]
    assert 0 <= found["overviewTop"] < found["verdictsTop"] < found["contentsTop"]
    assert found["overviewTop"] < found["height"]  # the results table starts on the first screen
    metrics = json.loads((folder / "metrics.json").read_text())
    methods = set(metrics["methods"])
    assert found["rows"] and set(found["rows"]) <= methods
    verdicts = {c["verdict"] for c in metrics["claims"]}
    shown = [b for b in found["badges"] if b["text"] in verdicts]
    assert shown, found["badges"]
    colours = {b["text"]: b["colour"] for b in shown}
    assert len(set(colours.values())) == len(colours), colours  # each verdict its own colour
    assert all(c not in ("rgba(0, 0, 0, 0)", "transparent") for c in colours.values())
    assert found["links"] > 5 and found["missing"] == [], found["missing"]
