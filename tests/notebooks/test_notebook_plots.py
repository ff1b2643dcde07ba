"""The notebooks plot in their last cell under the inline backend, pick the newest run by time, sort bins by distance.

Nothing in omnibench switches the matplotlib backend (figures are ``Figure`` objects), so a
kernel's inline backend stays in place and the last cell of each notebook leaves a PNG.
"""

from __future__ import annotations

import dataclasses
import os
import shutil
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from omnibench.evaluation.bins import DistanceBin
from omnibench.manifest import Manifest
from tests.notebooks.test_notebooks import NOTEBOOKS, run_notebook, text_outputs

INLINE = "module://matplotlib_inline.backend_inline"


def run_without_run_dir(name: str) -> nbformat.NotebookNode:
    """Execute ``notebooks/<name>`` with no ``OMNIBENCH_RUN_DIR``: it picks its run itself."""
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
    return nb


def last_code_cell(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    return [c for c in nb.cells if c.cell_type == "code"][-1]


def has_png(cell: nbformat.NotebookNode) -> bool:
    return any(o.get("output_type") == "display_data" and "image/png" in o.get("data", {}) for o in cell.outputs)


def copy_run(run_dir: Path, dest: Path, started_utc: str, mtime: float) -> Path:
    """A copy of ``run_dir`` whose manifest says it started at ``started_utc``, its folder modified at ``mtime``."""
    shutil.copytree(run_dir, dest)
    dataclasses.replace(Manifest.load(dest), started_utc=started_utc).save(dest)
    os.utime(dest, (mtime, mtime))
    return dest


@pytest.fixture()
def inline_backend(monkeypatch):
    monkeypatch.setenv("MPLBACKEND", INLINE)


def test_explore_run_picks_the_newest_run_sorts_bins_and_plots(scene_run, tmp_path, monkeypatch, inline_backend):
    root = tmp_path / "runs"
    root.mkdir()
    # alphabetically last and modified last, but started first: not the newest run
    copy_run(scene_run, root / "aa-newer", "2030-01-01T00:00:00Z", mtime=1_000_000_000)
    copy_run(scene_run, root / "zz-older", "2020-01-01T00:00:00Z", mtime=2_000_000_000)
    monkeypatch.delenv("OMNIBENCH_RUN_DIR", raising=False)
    monkeypatch.setenv("OMNIBENCH_RUNS_ROOT", str(root))
    nb = run_without_run_dir("explore_run.ipynb")
    outputs = text_outputs(nb)
    assert "'aa-newer'" in outputs[0] and "'finished'" in outputs[0]
    header = outputs[1].splitlines()[0].split()
    finite = [c for c in header if "-" in c and c[0].isdigit()]
    by_distance = sorted(finite, key=lambda label: DistanceBin.parse(label))
    assert finite == by_distance and finite != sorted(finite), header  # "5-10" before "10-15", not text order
    assert header.index("all") > header.index(finite[-1])
    assert has_png(last_code_cell(nb))


def test_operating_curves_plots_in_its_last_cell(sweep_run, monkeypatch, inline_backend):
    nb = run_notebook("operating_curves.ipynb", sweep_run, monkeypatch)
    assert has_png(last_code_cell(nb))
