"""Faults around a run: a damaged cache or run directory, a dead worker, a missing executor, leftovers of a kill.

A damaged job of every stored file type is noticed (its SHA-256, size and row counts are recorded in
``job.json``), named in one warning line and recomputed; the run then has the metrics of a clean run.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path

import pandas as pd
import pytest

from omnibench import rundir
from omnibench.cli import main
from omnibench.errors import OmnibenchError
from omnibench.evaluation.stored import read_evaluations
from omnibench.runner.executors import LocalExecutor, WorkerDied
from tests.faults import crashing
from tests.faults.cases import CONFIG
from tests.faults.harness import Case, check_outcome, run_cli
from tests.runner.conftest import metrics_of


def _main(argv: list[str]) -> int:
    try:
        main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


@pytest.fixture(scope="module")
def clean(tmp_path_factory) -> dict[str, Path]:
    """A finished run of the fault config and the cache it filled (never modified by the tests)."""
    root = tmp_path_factory.mktemp("clean")
    (root / "c.yaml").write_text(CONFIG)
    old = os.environ.get("OMNIBENCH_CACHE")
    os.environ["OMNIBENCH_CACHE"] = str(root / "cache")
    try:
        assert _main(["run", str(root / "c.yaml"), "--run-dir", str(root / "run"), "--workers", "1", "--quiet"]) == 0
    finally:
        if old is None:
            os.environ.pop("OMNIBENCH_CACHE", None)
        else:
            os.environ["OMNIBENCH_CACHE"] = old
    return {"root": root, "config": root / "c.yaml", "cache": root / "cache", "run": root / "run"}


def _copy(clean: dict[str, Path], tmp: Path, monkeypatch) -> Path:
    shutil.copytree(clean["cache"], tmp / "cache")
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp / "cache"))
    return tmp / "cache" / "jobs"


def _job_with(jobs: Path, name: str, rows: bool = False) -> Path:
    """The first job folder holding ``name``; with ``rows``, the first whose table has rows to lose (job ids, and
    so their order, change with the code fingerprint)."""
    (folder,) = [d for d in sorted(jobs.iterdir()) if (d / name).is_file()
                 and (not rows or len(pd.read_parquet(d / name)) >= 1)][:1]
    return folder


def _zero_head(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[:64] = bytes(64)
    path.write_bytes(bytes(data))


def _half_rows(path: Path) -> None:
    """Keep the first half of the rows (none of a one-row table): a valid Parquet file that lost rows."""
    df = pd.read_parquet(path)
    assert len(df) >= 1, f"{path.name} has no rows to lose"
    df.iloc[: len(df) // 2].to_parquet(path, index=False)


def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


DAMAGES = {"64 zero bytes": _zero_head, "half its rows": _half_rows, "truncated": _truncate,
           "deleted": lambda p: p.unlink(), "emptied": lambda p: p.write_bytes(b"")}
STORED = ["detections.parquet", "timings.parquet", "pixels.parquet", "tracks-paper_kalman.parquet",
          "timings-paper_kalman.parquet", "matches-0.parquet", "matches-1.parquet", "evaluation.json"]
CACHE_CASES = [(f, d) for f in STORED for d in DAMAGES
               if not (d == "half its rows" and not f.endswith(".parquet"))
               and (d in ("64 zero bytes", "half its rows") or f in ("detections.parquet", "evaluation.json"))]


@pytest.mark.parametrize(("name", "damage"), CACHE_CASES, ids=[f"{f} {d}" for f, d in CACHE_CASES])
def test_damaged_cache_file_is_recomputed_with_a_warning(clean, tmp_path, monkeypatch, capsys, name, damage):
    jobs = _copy(clean, tmp_path, monkeypatch)
    folder = _job_with(jobs, name, rows=damage == "half its rows")
    DAMAGES[damage](folder / name)
    code, _, err = run_cli(["run", str(clean["config"]), "--run-dir", str(tmp_path / "run"), "--workers", "1",
                            "--quiet"], capsys)
    assert code == 0, err
    warnings = [line for line in err.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 1 and f"job {folder.name}:" in warnings[0] and name in warnings[0], err
    assert "Traceback" not in err
    assert metrics_of(tmp_path / "run") == metrics_of(clean["run"])
    assert rundir.job_problem(folder) is None


CLIP_CASES = [("clip.omnibench.json", "truncated"), ("frames.obf", "64 zero bytes"), ("labels/000003.png", "deleted"),
              ("files.json", "deleted")]


@pytest.mark.parametrize(("name", "damage"), CLIP_CASES, ids=[f"clip {f} {d}" for f, d in CLIP_CASES])
def test_damaged_cached_clip_is_generated_again_with_a_warning(clean, tmp_path, monkeypatch, capsys, name, damage):
    _copy(clean, tmp_path, monkeypatch)
    (folder,) = list((tmp_path / "cache" / "clips").iterdir())
    assert (folder / name).is_file()
    DAMAGES[damage](folder / name)
    code, _, err = run_cli(["run", str(clean["config"]), "--run-dir", str(tmp_path / "run"), "--workers", "1",
                            "--quiet"], capsys)
    assert code == 0, err
    warnings = [line for line in err.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 1 and "clip " in warnings[0] and "generating it again" in warnings[0], err
    assert rundir.job_problem(folder, rundir.CLIP_RECORD) is None
    assert metrics_of(tmp_path / "run") == metrics_of(clean["run"])


@pytest.mark.parametrize("edit", ["no checksums", "malformed"])
def test_damaged_job_record_is_recomputed(clean, tmp_path, monkeypatch, capsys, edit):
    jobs = _copy(clean, tmp_path, monkeypatch)
    folder = _job_with(jobs, "detections.parquet")
    meta = folder / rundir.JOB_META
    if edit == "no checksums":
        doc = json.loads(meta.read_text())
        del doc["files"]
        meta.write_text(json.dumps(doc))
    else:
        meta.write_text('{"kind": "detect", ')
    code, _, err = run_cli(["run", str(clean["config"]), "--run-dir", str(tmp_path / "run"), "--workers", "1",
                            "--quiet"], capsys)
    assert code == 0 and f"warning: job {folder.name}:" in err, err
    assert metrics_of(tmp_path / "run") == metrics_of(clean["run"])


def test_damaged_run_directory_is_recomputed_on_resume(clean, tmp_path, monkeypatch, capsys):
    _copy(clean, tmp_path, monkeypatch)
    run = tmp_path / "run"
    shutil.copytree(clean["run"], run)
    (run / rundir.METRICS).unlink()
    folder = _job_with(run / "jobs", "detections.parquet")
    _zero_head(folder / "detections.parquet")
    code, _, err = run_cli(["run", "--resume", str(run), "--workers", "1", "--quiet"], capsys)
    assert code == 0 and f"warning: job {folder.name}:" in err, err
    assert metrics_of(run) == metrics_of(clean["run"])


def test_run_directories_hold_copies_not_links_of_cache_files(clean):
    for path in (clean["run"] / "jobs").rglob("*"):
        if path.is_file():
            cached = clean["cache"] / "jobs" / path.parent.name / path.name
            assert path.stat().st_nlink == 1 and not os.path.samefile(path, cached), path


def _forge(folder: Path, marker: Path) -> None:
    """Rewrite a job's ``evaluation.json`` to name a callable, and its checksums to match (a consistent forgery)."""
    forged = {"schema": 1, "evaluations": [{"$": "dataclass", "cls": "os:system", "v": {"command": f"touch {marker}"}}]}
    (folder / "evaluation.json").write_text(json.dumps(forged))
    meta = json.loads((folder / rundir.JOB_META).read_text())
    rundir.seal_job(folder, {k: v for k, v in meta.items() if k != "files"})


def test_a_forged_evaluation_runs_no_code(clean, tmp_path, monkeypatch, capsys):
    """A consistent forgery (file and checksums rewritten) naming a callable is refused in one line; nothing runs."""
    jobs = _copy(clean, tmp_path, monkeypatch)
    marker = tmp_path / "marker"
    _forge(jobs / json.loads((clean["run"] / rundir.JOBS_INDEX).read_text())["evaluate"][0]["job_id"], marker)
    code, _, err = run_cli(["run", str(clean["config"]), "--run-dir", str(tmp_path / "run"), "--workers", "1",
                            "--quiet"], capsys)
    check_outcome(Case("forged", lambda t, m: None, [], 2, r"evaluation\.json$", "is not a dataclass"), code, err)
    assert not marker.exists()
    assert not (tmp_path / "run" / rundir.METRICS).exists()


def test_a_forged_evaluation_of_a_reading_fails_that_reading_and_runs_no_code(clean, tmp_path, monkeypatch, capsys):
    """The same forgery in a re-scoring reading's job: that reading fails with the reason, the run's metrics stand."""
    from omnibench.paper.reading_record import ReadingsRecord

    jobs = _copy(clean, tmp_path, monkeypatch)
    marker = tmp_path / "marker"
    reading = ReadingsRecord.load(clean["run"]).get("box_overlap")
    _forge(jobs / reading.jobs[0], marker)
    code, _, err = run_cli(["run", str(clean["config"]), "--run-dir", str(tmp_path / "run"), "--workers", "1",
                            "--quiet"], capsys)
    assert code == 1 and "Traceback" not in err and not marker.exists()
    record = ReadingsRecord.load(tmp_path / "run")
    failed = [r for r in record.readings if r.status == "failed"]
    assert [r.id for r in failed] == ["box_overlap"] and "is not a dataclass" in failed[0].reason
    assert (tmp_path / "run" / rundir.METRICS).is_file() and record.get("iou_0.5").status == "done"


@pytest.mark.parametrize(("text", "what"), [
    ('{"schema": 99, "evaluations": []}', "schema 99"),
    ('{"schema": 1, "evaluations": [{"$": "ndarray", "dtype": "|O", "shape": [1], "b": ""}]}', "not a plain numeric"),
    ('{"schema": 1, "evaluations": [{"$": "frame", "b": "bm90IHBhcnF1ZXQ="}]}', "malformed frame"),
    ('{"schema": 1, "evaluations": [{"$": "dataclass", "cls": "subprocess:Popen", "v": {}}]}', "not a dataclass"),
    ('{"schema": 1, "evaluations": [{"$": "dataclass", "cls": "never_imported_module:X", "v": {}}]}',
     "not from a loaded module"),
    ('{"schema": 1, "evaluations": [{"$": "dataclass", "cls": "omnibench.evaluation.api:JobEvaluation", "v": {}}]}',
     "fields of"),
    ('{"schema": 1, "evaluations": [[1, 2]]}', "not a job evaluation"),
    ('{"schema": 1, "evaluations": [', "malformed JSON"),
])
def test_stored_evaluation_reader_refuses_what_it_did_not_write(tmp_path, text, what):
    path = tmp_path / "evaluation.json"
    path.write_text(text)
    with pytest.raises(OmnibenchError) as info:
        read_evaluations(path)
    assert what in info.value.what and str(path) in info.value.where


def test_stale_temporary_folders_are_removed_live_ones_kept(clean, tmp_path, monkeypatch, capsys):
    jobs = _copy(clean, tmp_path, monkeypatch)
    stale = jobs / ".deadbeef.tmp-999999999-x1"
    live = jobs / f".cafe.tmp-{os.getpid()}-x2"
    for d in (stale, live):
        d.mkdir()
        (d / "detections.parquet").write_bytes(b"x" * 1000)
    code, _, err = run_cli(["run", str(clean["config"]), "--run-dir", str(tmp_path / "run"), "--workers", "1",
                            "--quiet"], capsys)
    assert code == 0, err
    assert not stale.exists() and live.is_dir()


def test_missing_dask_leaves_no_run_folder_and_fails_a_resumed_run(clean, tmp_path, monkeypatch, capsys):
    """The executor cannot start: a new run leaves no folder (it failed before its first job), a resumed one is
    marked failed, never stuck at running."""
    _copy(clean, tmp_path, monkeypatch)
    monkeypatch.setitem(sys.modules, "distributed", None)
    dask = Case("dask", lambda t, m: None, [], 2, r"executor\.kind$", "dask is not installed")
    code, _, err = run_cli(["run", str(clean["config"]), "--run-dir", str(tmp_path / "run"), "--executor", "dask",
                            "--quiet"], capsys)
    check_outcome(dask, code, err)
    assert not (tmp_path / "run").exists()
    shutil.copytree(clean["run"], tmp_path / "old")
    code, _, err = run_cli(["run", "--resume", str(tmp_path / "old"), "--executor", "dask", "--quiet"], capsys)
    check_outcome(dask, code, err)
    assert json.loads((tmp_path / "old" / "manifest.json").read_text())["status"] == "failed"


def test_run_killed_while_reporting_is_not_finished_and_check_refuses_it(clean, tmp_path, monkeypatch, capsys):
    _copy(clean, tmp_path, monkeypatch)
    config = tmp_path / "c.yaml"
    config.write_text(CONFIG.replace("formats: []", "formats: [md]"))

    def killed(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("omnibench.api.build_report", killed)
    code, _, err = run_cli(["run", str(config), "--run-dir", str(tmp_path / "run"), "--workers", "1", "--quiet"],
                           capsys)
    assert code == 130, err
    assert json.loads((tmp_path / "run" / "manifest.json").read_text())["status"] == "reporting"
    assert _main(["baseline", str(clean["run"]), "--out", str(tmp_path / "b.json")]) == 0
    code, _, err = run_cli(["check", str(tmp_path / "run"), "--baseline", str(tmp_path / "b.json")], capsys)
    check_outcome(Case("check", lambda t, m: None, [], 2, r"manifest\.json$", "not finished (status 'reporting'"),
                  code, err)
    monkeypatch.undo()
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    code, _, err = run_cli(["run", "--resume", str(tmp_path / "run"), "--workers", "1", "--quiet"], capsys)
    assert code == 0 and (tmp_path / "run" / "summary.md").is_file(), err
    assert json.loads((tmp_path / "run" / "manifest.json").read_text())["status"] == "finished"
    code, _, err = run_cli(["check", str(tmp_path / "run"), "--baseline", str(tmp_path / "b.json")], capsys)
    assert code == 0, err


def test_a_dead_worker_fails_only_its_own_job():
    pool = LocalExecutor(2)
    try:
        pool.submit("a", crashing.square, 3)
        pool.submit("dies", crashing.die)
        pool.submit("b", crashing.square, 4)
        results = {key: (value, error) for key, value, error in pool.results()}
        pool.submit("after", crashing.square, 5)
        results.update({key: (value, error) for key, value, error in pool.results()})
    finally:
        pool.close()
    assert results["a"] == (9, None) and results["b"] == (16, None) and results["after"] == (25, None)
    assert results["dies"][0] is None and isinstance(results["dies"][1], WorkerDied)
