"""Figures drawn by worker processes are the figures drawn in place, byte for byte, in every report file."""

from __future__ import annotations

import shutil

import pytest

from omnibench.reporting.assemble import assemble
from omnibench.reporting.figures import drawing
from omnibench.reporting.figures.common import new_figure, render
from omnibench.reporting.report import build_report, report_processes
from omnibench.rundir import RunDirectory


def _figure():
    fig, ax = new_figure((4.0, 3.0))
    ax.plot([0, 1, 2], [2.0, 0.5, 1.5], marker="o", label="a method")
    ax.set_title("distance")
    ax.legend()
    return fig


def test_a_figure_drawn_by_a_worker_has_the_bytes_drawn_in_place():
    in_place = render(_figure(), "f", "F", "caption")
    assert isinstance(in_place.files, tuple)
    with drawing.drawing_processes(2):
        pending = render(_figure(), "f", "F", "caption")
        assert not isinstance(pending.files, tuple)  # being drawn elsewhere
        assert pending.png == in_place.png and pending.svg == in_place.svg
    assert pending.png.startswith(b"\x89PNG") and b"<svg" in pending.svg


def test_one_process_draws_in_place():
    with drawing.drawing_processes(1):
        assert isinstance(render(_figure(), "f", "F", "caption").files, tuple)


def test_an_error_in_the_block_stops_the_processes_and_is_the_callers():
    with drawing.drawing_processes(2):
        finished = render(_figure(), "f", "F", "caption")
    assert finished.png.startswith(b"\x89PNG")  # drawn before the processes stopped
    with pytest.raises(RuntimeError, match="boom"):
        with drawing.drawing_processes(2):
            render(_figure(), "h", "H", "caption")
            raise RuntimeError("boom")
    assert isinstance(render(_figure(), "g", "G", "caption").files, tuple)  # outside the block: in place again


def test_a_report_drawn_on_two_processes_equals_one_drawn_on_one(scene_run, tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    shutil.copytree(scene_run, one)
    shutil.copytree(scene_run, two)
    build_report(one, processes=1)
    build_report(two, processes=2)
    figures = sorted(p.name for p in (one / "figures").iterdir())
    assert figures and figures == sorted(p.name for p in (two / "figures").iterdir())
    for name in figures:
        assert (one / "figures" / name).read_bytes() == (two / "figures" / name).read_bytes(), name
    for name in ("report.html", "summary.md"):
        assert (one / name).read_bytes() == (two / name).read_bytes(), name
    assert [f.name for f in assemble(RunDirectory(one), with_strip=False).figures()]


def test_the_report_uses_the_runs_workers(scene_run):
    workers = RunDirectory(scene_run).manifest.workers
    assert report_processes(scene_run) == max(1, min(workers or 1, 2))
