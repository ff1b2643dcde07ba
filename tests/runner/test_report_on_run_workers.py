"""``omnibench run`` writes its report while the run's executor is still open, drawing the figures on the run's own
worker processes (already started, omnibench imported): the files are those a report made in one process gives,
and a run without local workers (one worker) reports in its own process."""

from __future__ import annotations

import shutil
from concurrent.futures import ProcessPoolExecutor

import omnibench
from omnibench import api
from omnibench.config import load_config
from omnibench.reporting.report import build_report
from omnibench.runner.run import execute
from tests.runner.conftest import tiny_config


def _recording(monkeypatch):
    pools = []

    def recording(run_dir, formats, step=None, processes=1, pool=None):
        pools.append((processes, pool))
        if pool is not None:  # the run's workers are still running: they take work
            assert pool.submit(sum, [1, 2]).result() == 3
        return build_report(run_dir, formats, step, processes, pool)

    monkeypatch.setattr(api, "build_report", recording)
    return pools


def test_the_report_of_a_run_is_drawn_on_its_workers_with_the_files_of_one_process(tmp_path, shared_cache, monkeypatch):
    path = tiny_config(tmp_path, seconds=4)
    text = path.read_text()
    assert "formats: []" in text
    path.write_text(text.replace("formats: []", "formats: [md]"))
    pools = _recording(monkeypatch)
    outcome = omnibench.run(path, workers=2, run_dir=tmp_path / "run")
    assert [processes for processes, _ in pools] == [2]
    assert isinstance(pools[0][1], ProcessPoolExecutor)
    copy = tmp_path / "again"
    shutil.copytree(outcome.run_dir, copy)
    build_report(copy, ["md"], processes=1)  # the same report, every figure made in this process
    figures = sorted(p.name for p in (outcome.run_dir / "figures").iterdir())
    assert figures and any(name.endswith(".svg") for name in figures)
    for name in figures:
        assert (outcome.run_dir / "figures" / name).read_bytes() == (copy / "figures" / name).read_bytes(), name
    def without_run_line(path):  # the run line says when the run finished: the first report is written before
        return [line for line in path.read_text().splitlines() if not line.startswith("- **run**")]

    assert without_run_line(outcome.run_dir / "summary.md") == without_run_line(copy / "summary.md")


def test_a_run_on_one_worker_hands_its_report_no_pool(tmp_path, shared_cache):
    seen = []
    loaded = load_config(tiny_config(tmp_path, seconds=4))
    outcome = execute(loaded, workers=1, quiet=True, then=lambda done, pool: seen.append((done, pool)))
    assert seen == [(outcome, None)]
