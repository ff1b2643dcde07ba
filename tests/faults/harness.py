"""Running one fault case: the command in-process under a deadline, and the checks every case shares.

Every case asserts the same contract (docs/guarantees.md): the exit code; on an error, exactly one
``error: <file or key>: <what>`` line (after the usage line for command-line usage errors), no
traceback; and no partial output: no file of the case's folder is created or changed, apart from the
paths a case declares.
"""

from __future__ import annotations

import hashlib
import os
import re
import signal
import subprocess
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from omnibench.cli import main

#: Seconds a case may take before it counts as a hang.
CASE_TIMEOUT = 60


class CaseTimeout(BaseException):
    """A case ran past its deadline (a BaseException, so the CLI's own handlers do not catch it)."""


@dataclass(frozen=True)
class Case:
    """One bad input or fault.

    Parameters
    ----------
    id : str
        Short name (the test id).
    build : callable
        ``build(tmp, monkeypatch)`` writes the inputs into ``tmp``.
    argv : list of str
        The command line; ``{tmp}`` is replaced by the case folder.
    code : int
        Expected exit code.
    where : str
        Regex the error line (after ``error: ``) must match; a trailing ``$`` anchors it to the end of the
        location, just before the ``: `` that starts the message.
    what : str
        Fragment of the message.
    usage : bool
        A command-line usage error (its usage line comes first).
    may_create : tuple of str
        Paths (relative to ``tmp``, glob patterns) the command may create or change.
    subprocess : bool
        Run ``python -m omnibench`` in a child process (real standard streams: a path that is not UTF-8
        must still print; a crash of the interpreter is an exit code, not a lost test session).
    """

    id: str
    build: Callable[[Path, pytest.MonkeyPatch], None]
    argv: list[str]
    code: int = 2
    where: str = ""
    what: str = ""
    usage: bool = False
    may_create: tuple[str, ...] = field(default_factory=tuple)
    subprocess: bool = False


@contextmanager
def deadline(seconds: float) -> Iterator[None]:
    """Raise :class:`CaseTimeout` in this (main) thread after ``seconds``."""

    def expire(signum, frame):
        raise CaseTimeout(f"no answer within {seconds} s")

    old = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def snapshot(folder: Path) -> dict[str, str]:
    """Relative path -> SHA-256 of every file under ``folder``."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def run_cli(argv: list[str], capsys: pytest.CaptureFixture[str], timeout: float = CASE_TIMEOUT) -> tuple[int, str, str]:
    """Run ``omnibench argv`` in this process; return ``(exit code, stdout, stderr)``."""
    capsys.readouterr()
    code = 0
    with deadline(timeout):
        try:
            main(argv)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    out, err = capsys.readouterr()
    return code, out, err


def run_child(argv: list[str], cwd: Path, timeout: float = CASE_TIMEOUT) -> tuple[int, str, str]:
    """Run ``python -m omnibench argv`` in a child process (killed at the deadline); ``(exit code, stdout, stderr)``."""
    try:
        done = subprocess.run([sys.executable, "-m", "omnibench", *argv], cwd=cwd, capture_output=True,
                              timeout=timeout, env=os.environ.copy())
    except subprocess.TimeoutExpired:
        raise CaseTimeout(f"no answer within {timeout} s") from None
    return done.returncode, done.stdout.decode("utf-8", "replace"), done.stderr.decode("utf-8", "replace")


def check_outcome(case: Case, code: int, err: str) -> None:
    """The exit code and the one-line error of ``case``."""
    assert "Traceback" not in err, err
    lines = [line for line in err.splitlines() if line.strip()]
    if case.code == 0:
        assert not [line for line in lines if line.startswith("error:")], err
        return
    assert code == case.code, f"exit {code}, expected {case.code}: {err}"
    errors = [line for line in lines if line.startswith("error:")]
    assert len(errors) == 1, err
    if case.usage:
        assert lines[0].startswith("Usage:") and lines[-1] == errors[0], err
    else:
        assert lines == errors, f"more than the one error line: {err}"
    line = errors[0]
    assert "internal" not in line, line
    body = line[len("error: "):]
    assert ": " in body, line
    # a trailing ``$`` in ``case.where`` means: the location ends there (the message follows)
    pattern = case.where[:-1] + "(?=: )" if case.where.endswith("$") else case.where
    assert re.search(pattern, body), f"{line!r} does not name {case.where!r}"
    assert case.what in body, f"{line!r} does not say {case.what!r}"


def check_no_partial_output(case: Case, before: dict[str, str], after: dict[str, str]) -> None:
    """Nothing was created or changed under the case folder, apart from ``case.may_create``."""
    def allowed(name: str) -> bool:
        return any(Path(name).match(p) or name.startswith(p.rstrip("*")) for p in case.may_create)

    changed = sorted(k for k in after if before.get(k) != after[k] and not allowed(k))
    removed = sorted(k for k in before if k not in after and not allowed(k))
    assert not changed and not removed, f"created or changed: {changed}, removed: {removed}"


def run_case(case: Case, tmp: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """Build ``case`` in ``tmp`` (its own cache, ``tmp`` as working folder), run it, and check the shared contract."""
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp / "cache"))
    monkeypatch.chdir(tmp)
    case.build(tmp, monkeypatch)
    before = snapshot(tmp)
    argv = [a.replace("{tmp}", str(tmp)) for a in case.argv]
    code, _, err = run_child(argv, tmp) if case.subprocess else run_cli(argv, capsys)
    check_outcome(case, code, err)
    check_no_partial_output(case, before, snapshot(tmp))
