"""``build_report``: write ``report.html``, ``summary.md`` and ``figures/`` of a run directory.

Called by the runner at the end of a run and by ``omnibench report RUN_DIR``; it reads
only the stored results (``metrics.json``, ``manifest.json``, ``jobs.json`` and the job
tables), so a report can be rebuilt at any time without recomputing anything.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from concurrent.futures import Executor
from pathlib import Path

from omnibench import storage
from omnibench.errors import OmnibenchError
from omnibench.reporting.assemble import assemble
from omnibench.reporting.content import ReportContent
from omnibench.reporting.figures.later import figure_processes, submit_held
from omnibench.reporting.html_page import render_html
from omnibench.reporting.markdown import render_markdown
from omnibench.rundir import RunDirectory

FORMATS = ("html", "md")
REPORT_FILES = {"html": "report.html", "md": "summary.md"}
FIGURES_DIR = "figures"
#: Where the failure-case pages and their crops go (``docs/gallery.md``).
GALLERY_FOLDER = "gallery"


def build_report(run_dir: str | Path, formats: Iterable[str] = FORMATS,
                 step: Callable[[str], None] | None = None, processes: int = 1,
                 pool: Executor | None = None) -> list[Path]:
    """Rebuild the report files of a run directory from its stored results.

    Parameters
    ----------
    run_dir : str or Path
        A finished run directory.
    formats : iterable of {"html", "md"}
        Files to write: ``report.html`` and/or ``summary.md``; the figures (PNG and
        SVG) are always written to ``figures/``.
    step : callable, optional
        Called with a few words as each step starts (the sections and figures, the figure files, each format),
        for the run's progress lines.
    processes : int
        With 2 or more, the figures are made by that many worker processes while the report assembles the
        rest (:mod:`omnibench.reporting.figures.later`; the same files); 1 makes them in this process.
    pool : concurrent.futures.Executor, optional
        Worker processes that are already running (the run's own, at the end of ``omnibench run``): with 2 or
        more ``processes`` the figures are made there rather than in processes started for the report.

    Returns
    -------
    list of Path
        The report files written, in the order of ``formats``.

    Raises
    ------
    OmnibenchError
        An unknown format, or a directory that is not a finished run.
    """
    formats = list(dict.fromkeys(formats))
    unknown = [f for f in formats if f not in FORMATS]
    if unknown:
        raise OmnibenchError("--format", f"unknown report format {unknown[0]!r} (html or md)")
    say = step if step is not None else (lambda what: None)
    run = RunDirectory(run_dir)
    from omnibench.sweeps.points import load_points

    load_points(run.path)  # a malformed sweep_points.json is refused in one line before any step is announced
    with figure_processes(processes, pool):
        content = assemble(run, step=say)
        submit_held()  # the crops, held back until every figure went to the workers
        say(f"writing {len(content.figures())} figures (PNG and SVG)")
        write_figures(content, run.path / FIGURES_DIR, say)
    if content.pages():
        say(f"writing {len(content.pages())} failure-case pages ({GALLERY_FOLDER}/)")
    write_pages(content, run.path)
    written = []
    for fmt in formats:
        say(f"writing {REPORT_FILES[fmt]}")
        text = render_html(content) if fmt == "html" else render_markdown(content, FIGURES_DIR)
        written.append(storage.write_text(run.path / REPORT_FILES[fmt], text))
    return written


def report_processes(run_dir: str | Path) -> int:
    """How many processes draw the figures of a run's report (``processes`` of :func:`build_report`): the worker
    count of the run's executor, at most 2 and the machine's CPU count; 1 when its manifest does not say."""
    from omnibench.manifest import Manifest

    workers = Manifest.load(Path(run_dir)).workers or 1
    return max(1, min(workers, 2, os.cpu_count() or 1))


def write_figures(content: ReportContent, folder: Path, step: Callable[[str], None] | None = None) -> list[Path]:
    """Write every figure (PNG + SVG) and image (PNG) of the content into ``folder``; ``step`` is told of each
    figure before it is written (waiting for it when another process makes it)."""
    paths: list[Path] = []
    figures = content.figures()
    for k, fig in enumerate(figures, 1):
        if step is not None and len(figures) > 1:
            step(f"writing figure {k}/{len(figures)}")
        paths += fig.save(folder)
    for section in content.sections:
        for image in section.images:
            paths.append(storage.write_bytes(folder / f"{image.name}.png", image.png))
    return paths


def write_pages(content: ReportContent, run_dir: Path) -> list[Path]:
    """Write every page beside the report (the failure-case galleries) and its crops into ``run_dir``."""
    from omnibench.reporting.gallery_html import gallery_html

    paths: list[Path] = []
    for gallery in content.pages():
        crops = [(run_dir / crop.file, crop.jpeg) for _, _, groups in gallery.kinds for g in groups for crop in g.crops]
        paths += storage.write_many(crops)
        paths.append(storage.write_text(run_dir / gallery.file, gallery_html(gallery, REPORT_FILES["html"])))
    return paths
