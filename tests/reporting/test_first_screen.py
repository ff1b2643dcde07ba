"""The report's first screen on real runs: the per-method table and verdict badges first, a table of contents whose
links resolve, [P]'s claims only for a run with [P]'s methods, config and manifest folded, the manifest's final status.

Two runs of the hand-made scene clip (:mod:`tests.reporting.scene_runs`), each written with its report by the
runner itself (so the report is built while the manifest still says ``reporting``): the scene config (proposed with
the paper's tracker, MOG2) and a run of MOG2 with SORT alone, which has none of [P]'s methods.
"""

from __future__ import annotations

import json
import textwrap
from html.parser import HTMLParser
from pathlib import Path

import pytest

from omnibench.evaluation.claims import VERDICTS
from omnibench.reporting.assemble import NO_PAPER_METHODS
from tests.reporting.scene_runs import cache_at, make_run, settings_block, write_scene_clip


class _Page(HTMLParser):
    """The structure the checks read: body-level blocks in order, ids, links, badges, folded blocks."""

    VOID = {"meta", "img", "br", "hr", "input", "link"}

    def __init__(self) -> None:
        super().__init__()
        self.stack: list[tuple[str, dict[str, str]]] = []
        self.blocks: list[tuple[str, str]] = []  # (tag, id) of every child of <body>, in order
        self.ids: list[str] = []
        self.links: list[str] = []
        self.badges: list[tuple[str, str, str]] = []  # (enclosing section id, class, text)
        self.pre: dict[str, tuple[list[str], str]] = {}  # section id -> (enclosing tags, text)
        self._text: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        a = {k: v or "" for k, v in attrs}
        if a.get("id"):
            self.ids.append(a["id"])
        if tag == "a" and a.get("href", "").startswith("#"):
            self.links.append(a["href"][1:])
        if self.stack and self.stack[-1][0] == "body":
            self.blocks.append((tag, a.get("id", "")))
        if tag in self.VOID:
            return
        self.stack.append((tag, a))
        if tag in ("span", "pre"):
            self._text = []

    def handle_endtag(self, tag):
        if tag in self.VOID:
            return
        while self.stack:
            open_tag, a = self.stack.pop()
            if open_tag == tag:
                break
        if tag == "span" and "badge" in a.get("class", "") and self._text is not None:
            self.badges.append((self._section(), a["class"], "".join(self._text)))
        if tag == "pre" and self._text is not None:
            self.pre[self._section()] = ([t for t, _ in self.stack], "".join(self._text))
        if tag in ("span", "pre"):
            self._text = None

    def handle_data(self, data):
        if self._text is not None:
            self._text.append(data)

    def _section(self) -> str:
        return next((a.get("id", "") for t, a in reversed(self.stack) if t in ("section", "nav")), "")


def _page(run_dir: Path) -> _Page:
    page = _Page()
    page.feed((run_dir / "report.html").read_text(encoding="utf-8"))
    return page


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory) -> Path:
    """The scene run (proposed + paper_kalman, mog2), its report written by the runner."""
    return make_run(tmp_path_factory.mktemp("front_paper"), name="front", formats="[html, md]")


@pytest.fixture(scope="module")
def baseline_run(tmp_path_factory) -> Path:
    """MOG2 with SORT on the scene clip: none of [P]'s methods."""
    from omnibench.api import run

    folder = tmp_path_factory.mktemp("front_baseline")
    clip = write_scene_clip(folder / "clip")
    config = folder / "baselines.yaml"
    config.write_text(textwrap.dedent(f"""\
        name: own
        clips:
          - path: {clip}
            id: scene
        detectors:
          - name: mog2
        trackers:
          - name: sort
            detectors: [mog2]
        """) + settings_block(folder, "[html, md]"))
    with cache_at(folder / "cache"):
        outcome = run(config, workers=1, executor="local")
    assert outcome.status == "finished", outcome.failures
    return Path(outcome.run_dir)


def test_overview_table_and_verdict_badges_come_first(paper_run):
    page = _page(paper_run)
    assert page.blocks[:4] == [("h1", ""), ("section", "overview"), ("section", "verdicts"), ("nav", "contents")]
    assert page.ids.index("overview-table") < page.ids.index("verdicts") < page.ids.index("claims")
    claims = json.loads((paper_run / "metrics.json").read_text())["claims"]
    first = [(cls, text) for section, cls, text in page.badges if section == "verdicts"]
    counts = {v: sum(c["verdict"] == v for c in claims) for v in VERDICTS}
    shown = [f"{n} {v}" for v, n in counts.items() if n]
    assert [text for _, text in first[:len(shown)]] == shown  # the counts, then one badge per claim, then the legend
    per_claim = first[len(shown):len(shown) + len(claims)]
    assert [text for _, text in per_claim] == [c["verdict"] for c in claims]
    assert all(cls == f"badge v-{text}" for cls, text in per_claim)
    assert [text for _, text in first[len(shown) + len(claims):]] == list(VERDICTS)  # the legend: all four
    table_badges = [text for section, _, text in page.badges if section == "claims"]
    assert table_badges[:len(claims)] == [c["verdict"] for c in claims]  # the claims table's verdict column


def test_overview_numbers_are_those_of_metrics_json(paper_run):
    metrics = json.loads((paper_run / "metrics.json").read_text())["methods"]
    md = (paper_run / "summary.md").read_text(encoding="utf-8")
    lines = md.splitlines()
    assert lines[0] == "# omnibench report: front" and lines[2] == "**Results per method**"
    table = [line for line in lines[3:lines.index("", lines.index("|---" + "|---" * 7 + "|"))] if line.startswith("| ")]
    rows = {cells[0]: cells for line in table for cells in [[c.strip() for c in line[1:-1].split(" | ")]]}
    header = rows.pop("method")
    assert header == ["method", "detection, moving within 25 m", "FP rate FP/(TP+FP)", "FP rate one-to-one", "MOTA",
                      "IDF1", "HOTA", "ms / frame (mean)"]
    assert list(rows)[:3] == ["proposed", "mog2", "proposed+paper_kalman"]
    proposed = metrics["proposed"]
    cell = proposed["motion_detection_rate"]["moving within 25 m"]["all"]["all"]["object"]
    fp = proposed["false_positives"]
    assert rows["proposed"][1].startswith(f"{100 * cell['rate']:.1f} %")
    assert rows["proposed"][2].startswith(f"{100 * fp['fp_rate']:.1f} %")
    assert rows["proposed"][3].startswith(f"{100 * fp['fp_rate_one_to_one']:.1f} %")
    assert rows["proposed"][4:7] == ["\u2013"] * 3  # a detector alone has no tracking figures: not applicable
    tracked = metrics["proposed+paper_kalman"]["tracking"]
    assert rows["proposed+paper_kalman"][4:7] == [f"{tracked['clear']['mota']:.3f}", f"{tracked['clear']['idf1']:.3f}",
                                                  f"{tracked['hota']['hota']:.3f}"]
    total = metrics["proposed+paper_kalman"]["timing"]["stages"]["total"]["mean_ms"]
    assert rows["proposed+paper_kalman"][7] == f"{total:.1f}"


@pytest.mark.parametrize("which", ["paper_run", "baseline_run"])
def test_every_contents_link_resolves(which, request):
    page = _page(request.getfixturevalue(which))
    contents = [i for i in page.links]
    assert len(contents) >= 10 and len(set(page.ids)) == len(page.ids)  # ids are unique
    missing = [link for link in contents if link not in page.ids]
    assert not missing
    for section in ("overview", "summary", "detection-rate", "tracking", "config", "manifest"):
        assert section in contents


@pytest.mark.parametrize("which", ["paper_run", "baseline_run"])
def test_config_and_manifest_are_folded_and_the_manifest_status_is_final(which, request):
    run_dir = request.getfixturevalue(which)
    page = _page(run_dir)
    for section in ("config", "manifest"):
        enclosing, _ = page.pre[section]
        assert "details" in enclosing, section
    embedded = json.loads(page.pre["manifest"][1])
    stored = json.loads((run_dir / "manifest.json").read_text())
    assert stored["status"] == embedded["status"] == "finished"  # not "reporting", which it was while being written
    assert "reporting" not in next(line for line in (run_dir / "summary.md").read_text().splitlines()
                                   if line.startswith("- **run**"))


def test_a_run_without_the_papers_methods_has_no_claims_section_and_says_why(baseline_run):
    page = _page(baseline_run)
    assert page.blocks[:4] == [("h1", ""), ("section", "overview"), ("p", "claims-absent"), ("nav", "contents")]
    assert "claims" not in page.ids and "verdicts" not in page.ids and not page.badges
    html = (baseline_run / "report.html").read_text(encoding="utf-8")
    assert NO_PAPER_METHODS.replace("'", "&#x27;") in html
    md = (baseline_run / "summary.md").read_text(encoding="utf-8")
    assert "none of [P]'s methods" in md and "## Claims of [P]" not in md
    assert "**Results per method**" in md and "| mog2+sort |" in md
