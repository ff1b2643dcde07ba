"""The notebooks run, top to bottom, on small real runs, and are committed without outputs (``docs/sweeps.md``).

Each notebook reads its run directory from ``OMNIBENCH_RUN_DIR`` and is executed by nbclient
in a fresh IPython kernel of this interpreter, from ``notebooks/`` as its working directory.
"""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"


def run_notebook(name: str, run_dir: Path, monkeypatch) -> nbformat.NotebookNode:
    """Execute ``notebooks/<name>`` on ``run_dir``; return the executed notebook (the file is not written)."""
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    monkeypatch.setenv("OMNIBENCH_RUN_DIR", str(run_dir))
    NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
    return nb


def text_outputs(nb: nbformat.NotebookNode) -> list[str]:
    """The plain-text result of every code cell ('' for a cell without one), in order."""
    out = []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        texts = [o.get("data", {}).get("text/plain", "") or o.get("text", "") for o in cell.outputs]
        out.append("".join(texts))
    return out


@pytest.mark.parametrize("name", sorted(p.name for p in NOTEBOOKS.glob("*.ipynb")))
def test_notebooks_are_committed_without_outputs(name):
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    nbformat.validate(nb)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, f"{name}: clear the outputs before committing"


def test_explore_run_runs(scene_run, monkeypatch):
    nb = run_notebook("explore_run.ipynb", scene_run, monkeypatch)
    outputs = text_outputs(nb)
    assert "'finished'" in outputs[0]
    assert "proposed" in outputs[1] and "mog2" in outputs[1]  # the detection-rate pivot has one row per method


def test_operating_curves_runs(sweep_run, monkeypatch):
    nb = run_notebook("operating_curves.ipynb", sweep_run, monkeypatch)
    table, _, rates, picks, sens, _ = text_outputs(nb)
    assert "proposed-th120" in table and "con1-tf60" in table
    assert "Proposed 5.8 %" in rates and "Con 1 11.3 %" in rates
    assert "proposed-th" in picks  # a proposed point within the FP budget is picked
    assert "min_contour_length" in sens
    assert any(o.get("output_type") == "display_data" and "image/png" in o.get("data", {})
               for c in nb.cells if c.cell_type == "code" for o in c.outputs)
