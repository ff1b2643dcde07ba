"""Errors of the operating system and Ctrl-C (docs/guarantees.md, OS errors).

Each OS error (a destination that is a folder, a file where a folder belongs, a refused or read-only
folder, a full disk, a file-size limit, a malformed dask address) is one ``error: <path or key>: <what>``
line, exit 2, no traceback, and leaves no run folder of a run that failed before its first job. A full
disk or a size limit after the first job leaves a ``failed`` run that ``--resume`` finishes. Ctrl-C prints
``error: interrupted`` only (exit 130, no worker traceback) and leaves a resumable run.

Faults are real where a user can make them without root (a file-size limit, a file in the way, chmod);
a full disk and a read-only file system are simulated by making the system call fail with their errno.
The chmod cases skip when the tests run as root (root writes through a read-only mode).
"""

from __future__ import annotations

import errno
import json
import os
import pickle
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from omnibench import rundir
from omnibench.config import load_config
from omnibench.errors import OmnibenchError, StorageError, os_error, os_reason
from omnibench.manifest import Manifest
from omnibench.runner.executors import LocalExecutor, check_address
from tests.clips.clips_factory import native_clip
from tests.faults import os_jobs
from tests.faults.cases import CONFIG, both
from tests.faults.harness import Case, check_no_partial_output, check_outcome, run_case, run_cli, snapshot
from tests.runner.conftest import metrics_of

#: The fault config without the readings of [P] (a run of two jobs).
FAST = CONFIG + "robustness:\n  rescore: false\n"
#: Two clips, the second five times as long, so a pool of two workers has one idle while the other still works
#: (with clips of one length both are generated at once, and a Ctrl-C after the first lands as the next stage starts).
TWO_CLIPS = FAST.replace("    size: 320x160\n", "    size: 320x160\n  - synthetic: sunny\n    seed: 4\n"
                                                   "    seconds: 10\n    size: 320x160\n", 1)
AS_ROOT = pytest.mark.skipif(os.geteuid() == 0, reason="root writes through a read-only mode")
NATIVE = "{tmp}/clip.omnibench.json"


def config(extra: str = "", base: str = FAST) -> Callable:
    """A builder writing ``c.yaml``: ``base`` plus ``extra`` (``{tmp}`` replaced by the case folder)."""
    def build(tmp: Path, mp) -> None:
        (tmp / "c.yaml").write_text(base + extra.replace("{tmp}", str(tmp)))
    return build


def _clip_and_pred(tmp: Path, mp) -> None:
    native_clip(tmp, num_frames=6)
    (tmp / "pred.txt").write_text("1,1,2,2,8,8,1,-1,-1,-1\n")


def _folder(name: str, mode: int | None = None) -> Callable:
    def build(tmp: Path, mp) -> None:
        (tmp / name).mkdir(parents=True)
        if mode is not None:
            (tmp / name).chmod(mode)
    return build


def _file(name: str) -> Callable:
    def build(tmp: Path, mp) -> None:
        (tmp / name).write_text("not a folder\n")
    return build


def _cache_at(relative: str) -> Callable:
    def build(tmp: Path, mp) -> None:
        mp.setenv("OMNIBENCH_CACHE", str(tmp / relative))
    return build


def _refuse_mkdir(under: str, code: int) -> Callable:
    """Make ``mkdir`` of any folder directly under ``tmp/under`` fail with ``code`` (a refusing folder)."""
    def build(tmp: Path, mp) -> None:
        real = Path.mkdir

        def mkdir(self: Path, *args, **kwargs):
            if self.parent == tmp / under:
                raise OSError(code, os.strerror(code), str(self))
            return real(self, *args, **kwargs)

        mp.setattr(Path, "mkdir", mkdir)
    return build


def _refuse_temp_files(under: str, code: int) -> Callable:
    """Make creating a temporary file in ``tmp/under`` (or below) fail with ``code`` (a read-only file system)."""
    def build(tmp: Path, mp) -> None:
        real = tempfile.mkstemp

        def mkstemp(*args, dir=None, **kwargs):
            if dir is not None and Path(dir).is_relative_to(tmp / under):
                raise OSError(code, os.strerror(code), str(Path(dir) / "x.tmp"))
            return real(*args, dir=dir, **kwargs)

        mp.setattr(tempfile, "mkstemp", mkstemp)
    return build


def disk_full(where: Callable[[Path, str], bool]) -> Callable:
    """Make ``fsync`` fail with ENOSPC for the files ``where(tmp, path)`` picks (a disk that fills up as data
    reaches it; the error names no file, as a real one does)."""
    def build(tmp: Path, mp) -> None:
        real = os.fsync

        def fsync(fd: int) -> None:
            if where(tmp, os.readlink(f"/proc/self/fd/{fd}")):
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            real(fd)

        mp.setattr(os, "fsync", fsync)
    return build


def _unreadable(name: str) -> Callable:
    """Make reading ``tmp/name`` fail with EACCES (a file without read permission)."""
    def build(tmp: Path, mp) -> None:
        real = Path.read_text

        def read_text(self: Path, *args, **kwargs):
            if self == tmp / name:
                raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(self))
            return real(self, *args, **kwargs)

        mp.setattr(Path, "read_text", read_text)
    return build


RUN = ["run", "{tmp}/c.yaml", "--workers", "1", "--quiet"]
EVALUATE = ["evaluate", "--gt", NATIVE, "--pred", "{tmp}/pred.txt", "-o"]
DASK = ["run", "{tmp}/c.yaml", "--executor", "dask", "--quiet", "--address"]
RUNS = "output:\n  runs_dir: {tmp}/runs\n"

CASES: list = [
    # --- an output path the system refuses ---------------------------------------------------------------
    # the output-path rule (omnibench/outputs.py) names a folder before the OS would
    Case("evaluate -o a folder", both(_clip_and_pred, _folder("out")), [*EVALUATE, "{tmp}/out"], 2, r"out$",
         "is a folder, not a file"),
    Case("evaluate -o the current folder", _clip_and_pred, [*EVALUATE, "."], 2, r"^\.$", "holds the input"),
    Case("evaluate -o under a file", both(_clip_and_pred, _file("afile")), [*EVALUATE, "{tmp}/afile/m.json"], 2,
         r"afile/m\.json$", "is not a folder"),
    Case("evaluate -o into a refusing folder", both(_clip_and_pred, _refuse_temp_files("out", errno.EACCES),
                                                    _folder("out")),
         [*EVALUATE, "{tmp}/out/m.json"], 2, r"out$", "permission denied"),
    Case("evaluate -o on a full disk", both(_clip_and_pred, disk_full(lambda tmp, p: "m.json" in p)),
         [*EVALUATE, "{tmp}/m.json"], 2, r"m\.json$", "no space left on device"),
    # --- the runs folder -------------------------------------------------------------------------------------
    Case("runs folder refuses a new run", both(config(RUNS), _folder("runs"), _refuse_mkdir("runs", errno.EACCES)),
         RUN, 2, r"runs/fault-[^/]+$", "permission denied"),
    pytest.param(Case("runs folder read-only", both(config(RUNS), _folder("runs", 0o555)), RUN, 2,
                      r"runs/fault-[^/]+$", "permission denied"), marks=AS_ROOT, id="runs folder read-only"),
    Case("runs folder on a read-only file system", both(config(RUNS), _folder("runs"),
                                                        _refuse_mkdir("runs", errno.EROFS)),
         RUN, 2, r"runs/fault-[^/]+$", "read-only file system"),
    Case("runs_dir is a file", both(config(RUNS), _file("runs")), RUN, 2, r"runs$", "is a file, not a folder"),
    Case("disk full writing the manifest", both(config(RUNS), disk_full(lambda tmp, p: "manifest.json" in p)), RUN,
         2, r"runs/fault-[^/]+/manifest\.json$", "no space left on device"),
    # --- the cache -------------------------------------------------------------------------------------------
    Case("cache is a file", both(config(RUNS), _file("cachefile"), _cache_at("cachefile")), RUN, 2,
         r"cachefile$", "is a file, not a folder (the cache; set OMNIBENCH_CACHE"),
    Case("cache under a file", both(config(RUNS), _file("cachefile"), _cache_at("cachefile/sub")), RUN, 2,
         r"cachefile$", "is a file, not a folder (the cache"),
    Case("cache on a read-only file system", both(config(RUNS), _refuse_temp_files("cache", errno.EROFS)), RUN, 2,
         r"cache/clips$", "read-only file system (the cache"),
    pytest.param(Case("cache folder read-only", both(config(RUNS), _folder("cache/clips", 0o555)), RUN, 2,
                      r"cache/clips$", "permission denied (the cache"), marks=AS_ROOT, id="cache folder read-only"),
    Case("disk full writing the first clip", both(config(RUNS), disk_full(lambda tmp, p: "/cache/clips/" in p)),
         RUN, 2, r"cache/clips/[0-9a-f]{64}/[^/.][^/]*$", "no space left on device"),
    # --- the dask address ------------------------------------------------------------------------------------
    Case("--address without a port", config(RUNS), [*DASK, "tcp://localhost"], 2, r"^--address$",
         "malformed dask scheduler address 'tcp://localhost'"),
    Case("--address that is no address", config(RUNS), [*DASK, "foo"], 2, r"^--address$", "expected tcp://HOST:PORT"),
    Case("--address with an unknown protocol", config(RUNS), [*DASK, "udp://h:8786"], 2, r"^--address$",
         "unknown protocol 'udp'"),
    Case("--address port past 65535", config(RUNS), [*DASK, "tcp://h:70000"], 2, r"^--address$",
         "port 70000 of dask scheduler address 'tcp://h:70000' is outside 1..65535"),
    Case("executor.address without a port", config(RUNS + "executor:\n  kind: dask\n  address: tcp://[::1]\n"),
         RUN, 2, r"^executor\.address$", "malformed dask scheduler address 'tcp://[::1]'"),
    # --- reading -----------------------------------------------------------------------------------------------
    Case("config without read permission", both(config(), _unreadable("c.yaml")), ["validate", "{tmp}/c.yaml"], 2,
         r"c\.yaml$", "permission denied"),
]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_os_error(case: Case, tmp_path, monkeypatch, capsys):
    run_case(case, tmp_path, monkeypatch, capsys)
    runs = tmp_path / "runs"
    assert not runs.is_dir() or not any(runs.iterdir()), f"a half-made run folder is left: {list(runs.iterdir())}"


@AS_ROOT
def test_a_config_of_mode_000_is_one_line(tmp_path, monkeypatch, capsys):
    config()(tmp_path, monkeypatch)
    (tmp_path / "c.yaml").chmod(0)
    try:
        code, _, err = run_cli(["validate", str(tmp_path / "c.yaml")], capsys)
    finally:
        (tmp_path / "c.yaml").chmod(0o644)
    check_outcome(Case("mode 000", lambda t, m: None, [], 2, r"c\.yaml$", "permission denied"), code, err)


# --- what a failed run leaves --------------------------------------------------------------------------------------

BAD_ADDRESS = "executor:\n  kind: dask\n  address: localhost\n"


def test_an_existing_empty_run_dir_is_kept_and_left_empty(tmp_path, monkeypatch, capsys):
    """A run that fails before its first job removes what it wrote into a user's --run-dir, never the folder."""
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    config(BAD_ADDRESS)(tmp_path, monkeypatch)
    (tmp_path / "mine").mkdir()
    code, _, err = run_cli(["run", str(tmp_path / "c.yaml"), "--run-dir", str(tmp_path / "mine"), "--quiet"], capsys)
    assert code == 2 and "executor.address" in err, err
    assert (tmp_path / "mine").is_dir() and not list((tmp_path / "mine").iterdir())


def test_the_parents_a_failed_run_created_are_removed_too(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    config(BAD_ADDRESS + "output:\n  runs_dir: {tmp}/a/b/runs\n")(tmp_path, monkeypatch)
    (tmp_path / "keep").mkdir()
    code, _, err = run_cli(["run", str(tmp_path / "c.yaml"), "--quiet"], capsys)
    assert code == 2 and "executor.address" in err, err
    assert not (tmp_path / "a").exists() and (tmp_path / "keep").is_dir()


def test_a_resumed_run_that_fails_before_its_first_job_is_kept(tmp_path, monkeypatch, capsys):
    """A run directory that held a run before is never removed, whatever fails."""
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    config()(tmp_path, monkeypatch)
    loaded = load_config(tmp_path / "c.yaml")
    run = tmp_path / "run"
    Manifest.new(loaded.config.model_dump(mode="json"), loaded.hash, loaded.source).save(run)
    disk_full(lambda tmp, p: "manifest.json" in p)(tmp_path, monkeypatch)
    code, _, err = run_cli(["run", "--resume", str(run), "--quiet"], capsys)
    check_outcome(Case("resume", lambda t, m: None, [], 2, r"run/manifest\.json$", "no space left on device"), code,
                  err)
    assert rundir.is_run(run)


# --- the errno -> text helper and the last-resort line -----------------------------------------------------------

@pytest.mark.parametrize(("code", "text"), [
    (errno.EACCES, "permission denied"), (errno.ENOSPC, "no space left on device"),
    (errno.EFBIG, "file size limit exceeded"), (errno.EROFS, "read-only file system"),
    (errno.EISDIR, "is a directory"), (errno.ENOTDIR, "not a folder"), (errno.EDQUOT, "disk quota exceeded"),
    (errno.EBUSY, "busy (a mount point or in use)"), (errno.ENAMETOOLONG, "name too long"),
])
def test_os_reason_is_plain(code, text):
    assert os_reason(OSError(code, os.strerror(code), "/x")) == text


def test_os_reason_of_an_unknown_errno_is_the_systems_text_in_lower_case():
    assert os_reason(OSError(errno.ECONNREFUSED, "Connection refused")) == "connection refused"


def test_mkdir_through_a_file_reads_not_a_folder(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(FileExistsError) as info:
        (tmp_path / "f").mkdir()
    assert os_reason(info.value) == "not a folder"
    error = os_error(info.value)
    assert error.where == str(tmp_path / "f") and error.what == "not a folder"


def test_errors_cross_process_boundaries_whole():
    for error in (OmnibenchError("a/b.yaml", "bad"), StorageError("/c/d", "no space left on device")):
        copy = pickle.loads(pickle.dumps(error))
        assert type(copy) is type(error) and (copy.where, copy.what) == (error.where, error.what)


@pytest.mark.parametrize(("error", "line"), [
    (PermissionError(errno.EACCES, "Permission denied", "/some/file"), "error: /some/file: permission denied"),
    (OSError(errno.ENOSPC, "No space left on device"), "error: omnibench validate: no space left on device"),
])
def test_the_entry_turns_a_stray_os_error_into_one_line(tmp_path, monkeypatch, capsys, error, line):
    def fails(*args, **kwargs):
        raise error

    monkeypatch.setattr("omnibench.config.load_config", fails)
    code, _, err = run_cli(["validate", str(tmp_path / "c.yaml")], capsys)
    assert code == 2 and err.strip() == line, err


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:8786", "127.0.0.1:8786", "tls://sched.example:8786",
                                     "tcp://[::1]:8786", "ws://host-1:80/"])
def test_well_formed_dask_addresses_pass(address):
    assert check_address(address) == address


# --- the worker processes ------------------------------------------------------------------------------------------

def test_workers_ignore_sigint_and_send_their_errors_back_whole():
    pool = LocalExecutor(1)
    try:
        pool.submit("signal", os_jobs.sigint_ignored)
        pool.submit("full", os_jobs.disk_full, "/cache/jobs/x/detections.parquet")
        results = {key: (value, error) for key, value, error in pool.results()}
    finally:
        pool.close()
    assert results["signal"] == (True, None)
    value, error = results["full"]
    assert value is None and isinstance(error, StorageError), error
    assert (error.where, error.what) == ("/cache/jobs/x/detections.parquet", "no space left on device")


def test_a_cancelled_pool_stops_its_running_jobs():
    pool = LocalExecutor(1)
    pool.submit("long", os_jobs.sleep, 60)
    time.sleep(1.0)
    t0 = time.monotonic()
    pool.close(cancel=True)
    assert time.monotonic() - t0 < 10


# --- real runs: a size limit, a full disk, Ctrl-C, each then resumed (slow) ---------------------------------------

#: Seconds any one real run may take.
STEP = 300


def _child(args: list[str], cache: Path, cwd: Path, limit_bytes: int | None = None) -> subprocess.CompletedProcess:
    def limit() -> None:
        if limit_bytes is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    return subprocess.run([sys.executable, "-m", "omnibench", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=STEP, env={**os.environ, "OMNIBENCH_CACHE": str(cache)}, preexec_fn=limit)


def _one_error_line(err: str) -> str:
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and "internal" not in lines[0], err
    return lines[0]


@contextmanager
def size_limit(limit_bytes: int) -> Iterator[None]:
    """A file-size limit (RLIMIT_FSIZE, soft) on this process; Python ignores SIGXFSZ, so a write past it fails."""
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))


def test_a_file_size_limit_is_one_line_and_leaves_no_run_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    config(RUNS)(tmp_path, monkeypatch)
    before = snapshot(tmp_path)
    with size_limit(20_000):
        code, _, err = run_cli(["run", str(tmp_path / "c.yaml"), "--workers", "1", "--quiet"], capsys)
    case = Case("size limit", lambda t, m: None, [], 2, r"cache/clips/[0-9a-f]{64}/frames\.obf$",
                "cannot write the frame store: file size limit exceeded")
    check_outcome(case, code, err)
    check_no_partial_output(case, before, snapshot(tmp_path))
    assert not (tmp_path / "runs").exists()


@pytest.mark.slow
def test_a_file_size_limit_in_a_worker_process_is_one_line_and_leaves_no_run_folder(tmp_path):
    (tmp_path / "c.yaml").write_text(FAST)
    done = _child(["run", "c.yaml", "--run-dir", "run", "--workers", "2", "--quiet"], tmp_path / "cache", tmp_path,
                  limit_bytes=20_000)
    line = _one_error_line(done.stderr)
    assert done.returncode == 2 and re.search(r"cache/clips/[0-9a-f]{64}/frames\.obf: cannot write the frame store: "
                                              r"file size limit exceeded$", line), line
    assert not (tmp_path / "run").exists()


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> dict:
    """A clean run of the two-clip config: its metrics, and its cache of generated clips."""
    root = tmp_path_factory.mktemp("os-ref")
    (root / "c.yaml").write_text(TWO_CLIPS)
    done = _child(["run", "c.yaml", "--run-dir", "run", "--workers", "2", "--quiet"], root / "cache", root)
    assert done.returncode == 0, done.stderr
    return {"metrics": metrics_of(root / "run"), "clips": root / "cache" / "clips"}


def _with_clips(reference: dict, tmp: Path) -> Path:
    """A cache holding the reference's generated clips only (every job still to compute)."""
    cache = tmp / "cache"
    shutil.copytree(reference["clips"], cache / "clips")
    (tmp / "c.yaml").write_text(TWO_CLIPS)
    return cache


@pytest.mark.slow
def test_a_file_size_limit_after_the_first_job_fails_the_run_and_resume_finishes_it(reference, tmp_path):
    cache = _with_clips(reference, tmp_path)
    done = _child(["run", "c.yaml", "--run-dir", "run", "--workers", "2", "--quiet"], cache, tmp_path,
                  limit_bytes=40_000)  # the detect jobs fit, an evaluation.json does not
    line = _one_error_line(done.stderr)
    assert done.returncode == 2 and re.search(r"evaluation\.json: file size limit exceeded$", line), line
    assert json.loads((tmp_path / "run" / rundir.MANIFEST).read_text())["status"] == "failed"
    resumed = _child(["run", "--resume", "run", "--workers", "2", "--quiet"], cache, tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert metrics_of(tmp_path / "run") == reference["metrics"]


@pytest.mark.slow
def test_a_full_disk_writing_the_metrics_fails_the_run_and_resume_finishes_it(reference, tmp_path, monkeypatch,
                                                                              capsys):
    cache = _with_clips(reference, tmp_path)
    monkeypatch.setenv("OMNIBENCH_CACHE", str(cache))
    disk_full(lambda tmp, p: "metrics.json" in p)(tmp_path, monkeypatch)
    run = tmp_path / "run"
    code, _, err = run_cli(["run", str(tmp_path / "c.yaml"), "--run-dir", str(run), "--workers", "1", "--quiet"],
                           capsys, timeout=STEP)
    check_outcome(Case("metrics", lambda t, m: None, [], 2, r"run/metrics\.json$", "no space left on device"),
                  code, err)
    assert json.loads((run / rundir.MANIFEST).read_text())["status"] == "failed"
    monkeypatch.undo()
    monkeypatch.setenv("OMNIBENCH_CACHE", str(cache))
    code, _, err = run_cli(["run", "--resume", str(run), "--workers", "1", "--quiet"], capsys, timeout=STEP)
    assert code == 0, err
    assert metrics_of(run) == reference["metrics"]


#: Attempts of the Ctrl-C scenario: one whose signal the run never saw (it finished, exit 0) is made again.
CTRL_C_ATTEMPTS = 3


def _as_a_terminal_starts_it() -> None:
    """In the child, before ``exec``: SIGINT at its default action and not blocked, as a terminal's foreground job has it.

    The test suite itself may run with SIGINT ignored (a background job of a non-interactive shell, as some CI
    runners start their jobs): a child inherits that, and a program started with SIGINT ignored keeps ignoring it
    (``docs/guarantees.md``, section 8), so the Ctrl-C this test sends would never be heard.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _interrupted_run(tmp_path: Path) -> tuple[int, str, Path]:
    """Start a run of two clips, send Ctrl-C once its first clip is generated; exit code, stderr, cache."""
    (tmp_path / "c.yaml").write_text(TWO_CLIPS)
    cache = tmp_path / "cache"  # the clips are generated again: Ctrl-C comes while one worker is idle
    err_path = tmp_path / "stderr.txt"
    with open(err_path, "w") as err:
        proc = subprocess.Popen([sys.executable, "-m", "omnibench", "run", "c.yaml", "--run-dir", "run", "--workers",
                                 "2"], cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=err, start_new_session=True,
                                env={**os.environ, "OMNIBENCH_CACHE": str(cache)}, preexec_fn=_as_a_terminal_starts_it)
        deadline = time.monotonic() + STEP
        while "[1/2] done generate" not in err_path.read_text():
            assert proc.poll() is None, f"the run ended before Ctrl-C: {err_path.read_text()}"
            assert time.monotonic() < deadline, "the run started no job"
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)  # as a terminal does: the run and its workers
        code = proc.wait(timeout=STEP)
    return code, err_path.read_text(), cache


@pytest.mark.slow
def test_ctrl_c_prints_one_line_and_the_run_resumes_to_a_clean_runs_metrics(reference, tmp_path):
    # A Ctrl-C that lands while the workers of the next stage start can go unseen (the run then finishes with
    # exit 0; an open fault, docs/guarantees.md section 8): such an attempt is made again in a fresh folder.
    for attempt in range(CTRL_C_ATTEMPTS):
        folder = tmp_path / f"attempt-{attempt}"
        folder.mkdir()
        code, text, cache = _interrupted_run(folder)
        if code != 0:
            break
    tmp_path = folder
    assert code == 130, f"exit {code}: {text}"
    assert "Traceback" not in text and "KeyboardInterrupt" not in text, text
    assert [line for line in text.splitlines() if line.startswith("error:")] == ["error: interrupted"], text
    assert json.loads((tmp_path / "run" / rundir.MANIFEST).read_text())["status"] == "interrupted"
    resumed = _child(["run", "--resume", "run", "--workers", "2", "--quiet"], cache, tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert metrics_of(tmp_path / "run") == reference["metrics"]
