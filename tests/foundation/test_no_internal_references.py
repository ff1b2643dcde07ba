"""Nothing a user reads cites a document outside the repository: no spec sections, issue numbers or register items.

The package (docstrings, comments, help and error texts), ``docs/``, ``configs/``, the notebooks,
README.md, CONTRIBUTING.md and the Makefile cite [P] by section and the repository's own pages
(``docs/reconstructions.md`` for the choices [P] leaves open), and so do a rendered report and the
``--help`` page of every command; the help pages also show no RST markup and no ``<bool>`` on switches.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import typer

from omnibench.cli.entry import main
from omnibench.cli.root import app

ROOT = Path(__file__).resolve().parents[2]

#: References to documents a user of the repository does not have.
INTERNAL = re.compile("|".join((
    r"\bspec §", r"\bspec section", r"\bspec \d", r"\bspec ``", r"\bspec `", r"\bthe spec\b", r"\bspec's\b",
    r"\bissues? #?\d", r"\bacceptance \d", r"\bregister (item|entr)", r"\bambiguity register",
    r"algorithms\.md", r"peers\.md", r"peers §", r"architecture\.md",
)), re.IGNORECASE)

SOURCES = ("omnibench/**/*.py", "omnibench/**/*.json", "docs/**/*.md", "configs/**/*.yaml", "notebooks/*.ipynb",
           "README.md", "CONTRIBUTING.md", "Makefile", "pyproject.toml")


def hits(text: str) -> list[str]:
    """The lines of ``text`` that cite an internal document, with their numbers."""
    return [f"{n}: {line.strip()}" for n, line in enumerate(text.splitlines(), 1) if INTERNAL.search(line)]


def files() -> list[Path]:
    found = sorted({p for pattern in SOURCES for p in ROOT.glob(pattern) if p.is_file()})
    assert len(found) > 100, found  # the globs did find the package
    return found


@pytest.mark.parametrize("pattern", ["spec §7.1", "Spec section 5", "spec 7.3", "(issue 20)", "Issue #5",
                                     "register items 11 and 12", "see algorithms.md", "issue 4 acceptance 3"])
def test_the_patterns_catch_each_kind_of_reference(pattern):
    assert hits(f"text ({pattern}) text")


@pytest.mark.parametrize("clean", ["[P] Sec. V-B", "docs/reconstructions.md#morphology", "ClipSpec(spec)",
                                   "SceneSpec", "spectrum", "the specification of [P]"])
def test_the_patterns_leave_the_projects_own_citations(clean):
    assert not hits(clean)


def test_no_file_a_user_reads_cites_an_internal_document():
    found = {str(p.relative_to(ROOT)): h for p in files() if (h := hits(p.read_text(encoding="utf-8")))}
    assert not found, found


def test_tests_cite_no_internal_document_either():
    found = {str(p.relative_to(ROOT)): h for p in sorted((ROOT / "tests").rglob("*.py"))
             if p.name != Path(__file__).name and (h := hits(p.read_text(encoding="utf-8")))}
    assert not found, found


def test_every_reconstructions_anchor_cited_exists():
    text = (ROOT / "docs" / "reconstructions.md").read_text(encoding="utf-8")
    anchors = {re.sub(r"[^a-z0-9 -]", "", h.strip().lower()).replace(" ", "-")
               for h in re.findall(r"^#+ (.+)$", text, re.MULTILINE)}
    cited = {m for p in [*files(), *(ROOT / "tests").rglob("*.py")]
             for m in re.findall(r"docs/reconstructions\.md#([a-z0-9-]+)", p.read_text(encoding="utf-8"))}
    assert cited and cited <= anchors, sorted(cited - anchors)


def test_a_rendered_report_cites_no_internal_document(sweep_run):
    for name in ("report.html", "summary.md"):
        text = (sweep_run / name).read_text(encoding="utf-8")
        assert "[P]" in text and not hits(text), (name, hits(text))


def command_paths() -> list[list[str]]:
    def walk(command, path):
        yield path
        for name, sub in sorted(getattr(command, "commands", {}).items()):
            yield from walk(sub, [*path, name])
    return list(walk(typer.main.get_command(app), []))


@pytest.mark.parametrize("path", command_paths(), ids=lambda p: " ".join(p) or "omnibench")
def test_help_of_every_command_is_plain_and_cites_no_internal_document(path, capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "200")
    try:
        main([*path, "--help"])
    except SystemExit as stop:
        assert stop.code in (0, None)
    out = capsys.readouterr().out
    assert "Usage" in out and "--help" in out
    assert not hits(out), hits(out)
    assert "``" not in out and "<bool>" not in out, out
