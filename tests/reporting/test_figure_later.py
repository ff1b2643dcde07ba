"""Figures made by worker processes are the figures made in place, byte for byte, in every report file."""

from __future__ import annotations

import shutil

import pandas as pd
import pytest

from omnibench.reporting.figures.common import RenderedFigure
from omnibench.reporting.figures.later import FigureLater, figure_processes
from omnibench.reporting.figures.timing import timing_figure
from omnibench.reporting.reference import load_paper_reference
from omnibench.reporting.report import build_report, report_processes
from omnibench.rundir import RunDirectory


def _timing() -> pd.DataFrame:
    return pd.DataFrame({"method": ["proposed", "proposed", "con1"], "stage": ["gamma", "background", "background"],
                         "ms_per_frame": [1.5, 4.0, 2.5]})


def _figure(**kw) -> RenderedFigure:
    return timing_figure(_timing(), load_paper_reference(), **kw)


def test_a_figure_made_by_a_worker_has_the_bytes_made_in_place():
    in_place = _figure()
    assert not isinstance(in_place, FigureLater)
    with figure_processes(2):
        later = _figure()
        assert isinstance(later, FigureLater)
        renamed = later.renamed("timing_again", "Again")
        assert (later.name, later.title, later.caption) == (in_place.name, in_place.title, in_place.caption)
        assert later.png == in_place.png and later.svg == in_place.svg
    assert (renamed.name, renamed.title, renamed.png) == ("timing_again", "Again", in_place.png)
    assert in_place.png.startswith(b"\x89PNG") and b"<svg" in in_place.svg


def test_one_process_makes_figures_in_place():
    with figure_processes(1):
        assert not isinstance(_figure(), FigureLater)


def test_a_workers_error_is_raised_where_the_figure_is_read():
    with figure_processes(2):
        broken = timing_figure(_timing().drop(columns="ms_per_frame"), load_paper_reference())
        with pytest.raises(Exception, match="ms_per_frame"):
            broken.png  # noqa: B018
    with pytest.raises(RuntimeError, match="boom"):
        with figure_processes(2):
            _figure()
            raise RuntimeError("boom")  # unfinished figures are cancelled, the error is the caller's
    assert not isinstance(_figure(), FigureLater)  # outside the block: in place again


@pytest.mark.slow
def test_a_report_made_on_two_processes_equals_one_made_on_one(scene_run, tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    shutil.copytree(scene_run, one)
    shutil.copytree(scene_run, two)
    build_report(one, processes=1)
    lines: list[str] = []
    build_report(two, step=lines.append, processes=2)
    waits = [line for line in lines if line.startswith("writing figure ")]
    assert waits == [f"writing figure {k}/{len(waits)}" for k in range(1, len(waits) + 1)] and len(waits) >= 6
    figures = sorted(p.name for p in (one / "figures").iterdir())
    assert len(figures) >= 6 and figures == sorted(p.name for p in (two / "figures").iterdir())
    for name in figures:
        assert (one / "figures" / name).read_bytes() == (two / "figures" / name).read_bytes(), name
    for name in ("report.html", "summary.md"):
        assert (one / name).read_bytes() == (two / name).read_bytes(), name


def test_the_report_uses_the_runs_workers(scene_run):
    workers = RunDirectory(scene_run).manifest.workers
    assert report_processes(scene_run) == max(1, min(workers or 1, 2))
