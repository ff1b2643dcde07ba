"""build_report on a real run directory: files, sections, numbers from metrics.json, no recomputation."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest
from typer.testing import CliRunner

from omnibench.cli import app
from omnibench.errors import OmnibenchError
from omnibench.reporting.report import build_report


class _Cells(HTMLParser):
    """Collects every table cell of a page as (table id, classes, text), and every <img>."""

    def __init__(self) -> None:
        super().__init__()
        self.cells: list[tuple[str, str, str]] = []
        self.images: list[dict[str, str]] = []
        self._table = ""
        self._cell: list[str] | None = None
        self._cls = ""

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._table = a.get("id", "")
        elif tag in ("td", "th"):
            self._cell, self._cls = [], a.get("class", "")
        elif tag == "img":
            self.images.append(a)

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.cells.append((self._table, self._cls, "".join(self._cell)))
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


@pytest.fixture(scope="module")
def built(scene_run: Path) -> Path:
    build_report(scene_run)
    return scene_run


def _cells(run_dir: Path) -> _Cells:
    parser = _Cells()
    parser.feed((run_dir / "report.html").read_text(encoding="utf-8"))
    return parser


def test_report_files_and_sections(built):
    html = (built / "report.html").read_text(encoding="utf-8")
    for section in ("summary", "detection-rate", "false-positives", "tracking", "timing", "pixel", "mot", "overlay",
                    "config", "manifest"):
        assert f'<section id="{section}">' in html, section
    for name in ("detection_rate_proposed", "detection_rate_all_methods", "false_positive_rate",
                 "position_difference_examples", "position_difference_distribution", "timing_by_stage"):
        assert (built / "figures" / f"{name}.png").stat().st_size > 1000
        assert (built / "figures" / f"{name}.svg").read_text().lstrip().startswith(("<?xml", "<svg"))
    assert (built / "figures" / "overlay_strip.png").is_file()
    assert "src=\"http" not in html and "<script" not in html  # self-contained, no scripts
    assert all(img["src"].startswith("data:image/png;base64,") for img in _cells(built).images)
    md = (built / "summary.md").read_text(encoding="utf-8")
    assert md.startswith("# omnibench report: scene") and "figures/detection_rate_proposed.png" in md


def test_numbers_come_from_metrics_json(built):
    metrics = json.loads((built / "metrics.json").read_text())["methods"]
    cells = _cells(built).cells
    fp_rows = [c for c in cells if c[0] == "fp-table"]
    ncol = 10  # method, paper method, rate, CI, FP, TP, FP/frame, duplicates, one-to-one rate, [P] column
    header = [text for _, _, text in fp_rows[:ncol]]
    body = [fp_rows[i:i + ncol] for i in range(ncol, len(fp_rows), ncol)]
    assert len(body) == 2  # proposed and mog2: one row per detector
    rate_col = header.index("FP rate (%)")
    for row in body:
        method = row[0][2]
        assert row[rate_col][2] == f"{100 * metrics[method]['false_positives']['fp_rate']:.1f}"
    innovation = metrics["proposed+paper_kalman"]["tracking"]["innovation_px"]
    headline = [text for table, _, text in cells if table == "headline-table"]
    assert f"{innovation:.2f} px" in headline


def test_paper_values_only_in_reference_cells(built):
    for table, cls, text in _cells(built).cells:
        if re.search(r"\b(5\.8|11\.3|10\.3|6\.2) ?%?$|1\.67 px|^28 ms|very high within 25 m", text) and table in (
                "headline-table", "fp-table"):
            assert "reference" in cls, (table, text)


def test_rebuild_reads_stored_results_only(built, monkeypatch):
    import omnibench.evaluation.api as evaluation_api
    from omnibench import registry

    def forbidden(*args, **kwargs):
        raise AssertionError("the report must not recompute")

    monkeypatch.setattr(evaluation_api, "evaluate_job", forbidden)
    monkeypatch.setattr(evaluation_api, "combine", forbidden)
    monkeypatch.setattr(registry.detectors, "create", forbidden)
    monkeypatch.setattr(registry.trackers, "create", forbidden)
    metrics_before = (built / "metrics.json").read_bytes()
    md_before = (built / "summary.md").read_bytes()
    svg_before = (built / "figures" / "detection_rate_all_methods.svg").read_bytes()
    paths = build_report(built, ["md", "html"])
    assert [p.name for p in paths] == ["summary.md", "report.html"]
    assert (built / "metrics.json").read_bytes() == metrics_before
    assert (built / "summary.md").read_bytes() == md_before  # deterministic
    assert (built / "figures" / "detection_rate_all_methods.svg").read_bytes() == svg_before


def test_bad_input_is_one_clear_error(built, tmp_path):
    with pytest.raises(OmnibenchError, match="unknown report format 'pdf'"):
        build_report(built, ["pdf"])
    with pytest.raises(OmnibenchError, match="not a run directory"):
        build_report(tmp_path)


def test_report_command(built):
    result = CliRunner().invoke(app, ["report", str(built), "--format", "md"])
    assert result.exit_code == 0, result.output
    assert result.output.strip().endswith("summary.md")



def test_report_of_a_run_with_a_failed_clip_names_the_failure(failed_run):
    build_report(failed_run, ["md"])
    md = (failed_run / "summary.md").read_text(encoding="utf-8")
    assert "failed: clip reader on clip broken" in md
    clips = next(line for line in md.splitlines() if line.startswith("- **clips**"))
    assert clips.count("scene (path ") == 1 and "broken.mp4" not in clips  # only the clip that ran
