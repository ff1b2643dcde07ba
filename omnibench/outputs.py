"""The one rule for every path a command writes (docs/guarantees.md, Outputs never replace what is not theirs).

A command lists what it is about to write as :class:`OutputTarget` values and claims them all with
:func:`claim_outputs` before it writes anything, so a refused output leaves no partial output. The rule:

* a target is never one of the command's inputs, never part of an input folder (an existing file or
  folder inside it) and never a folder holding an input, whatever the options;
* an existing file, or a non-empty folder, is replaced (written into) only when the command offers
  :data:`OVERWRITE` and it is given; otherwise one line ``error: <path>: <what> (use --overwrite to
  replace it)``;
* a file target that is a folder, a folder target that is a file, or a target below a file is refused;
* the same path named twice by one command is refused.

Paths are compared resolved (symbolic links followed, ``..`` removed); an existing target and an
existing input are also compared as files (hard links).
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from omnibench.errors import OmnibenchError

__all__ = ["OVERWRITE", "OutputKind", "OutputTarget", "claim_output", "claim_outputs"]

#: The option of every command that may replace an existing output.
OVERWRITE = "--overwrite"

#: What a target is: one file, or a folder the command writes files into.
OutputKind = Literal["file", "folder"]


@dataclass(frozen=True)
class OutputTarget:
    """One path a command is about to write.

    Parameters
    ----------
    path : Path
        The path as the user gave it (named so in the error line).
    what : str
        What the command writes there, with its article (``the baseline``, ``a run directory``).
    kind : {"file", "folder"}
        A file, or a folder the command creates and writes files into.
    """

    path: Path
    what: str
    kind: OutputKind = "file"


@dataclass(frozen=True)
class _Input:
    given: Path
    real: Path


def claim_outputs(targets: Iterable[OutputTarget], *, inputs: Iterable[str | Path | None] = (),
                  overwrite: bool = False, option: str | None = OVERWRITE, hint: str = "") -> tuple[Path, ...]:
    """Check every target against the rule (module docstring) before the command writes any of them.

    Nothing is created or changed here.

    Parameters
    ----------
    targets : iterable of OutputTarget
        Everything the command will write.
    inputs : iterable of path or None
        Every file and folder the command reads (None and missing paths are skipped).
    overwrite : bool
        The user gave ``option``: an existing file may be replaced, a non-empty folder written into.
    option : str or None
        The command's option that allows replacing (:data:`OVERWRITE`), or None when it offers none.
    hint : str
        What to do instead, said when the command offers no ``option``.

    Returns
    -------
    tuple of Path
        The targets' paths, in order.

    Raises
    ------
    OmnibenchError
        Naming the first target the rule refuses.
    """
    targets = tuple(targets)
    read = tuple(_Input(Path(p), _real(Path(p))) for p in inputs if p is not None and os.path.lexists(p))
    allowed = overwrite and option is not None
    seen: dict[Path, OutputTarget] = {}
    for target in targets:
        real = _real(target.path)
        if real in seen:
            raise OmnibenchError(str(target.path), f"is named twice, for {seen[real].what} and for {target.what}")
        seen[real] = target
        _refuse_inputs(target, real, read)
        _refuse_existing(target, real, allowed, option, hint)
    return tuple(t.path for t in targets)


def claim_output(path: str | Path, what: str, *, kind: OutputKind = "file",
                 inputs: Iterable[str | Path | None] = (), overwrite: bool = False,
                 option: str | None = OVERWRITE, hint: str = "") -> Path:
    """:func:`claim_outputs` for one target; returns its path."""
    return claim_outputs([OutputTarget(Path(path), what, kind)], inputs=inputs, overwrite=overwrite, option=option,
                         hint=hint)[0]


def _real(path: Path) -> Path:
    """``path`` absolute, symbolic links followed and ``..`` removed (a missing tail kept as written)."""
    return Path(os.path.realpath(path))


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _refuse_inputs(target: OutputTarget, real: Path, inputs: tuple[_Input, ...]) -> None:
    """Refuse a target that is an input, part of an input folder, or a folder holding an input."""
    instead = f"write {target.what} elsewhere"
    exists = os.path.lexists(real)
    for inp in inputs:
        if real == inp.real or (exists and _same_file(real, inp.real)):
            raise OmnibenchError(str(target.path), f"is one of this command's inputs ({instead})")
        if exists and inp.real.is_dir() and real.is_relative_to(inp.real):
            raise OmnibenchError(str(target.path), f"is part of the input {inp.given} ({instead})")
        if real.is_dir() and inp.real.is_relative_to(real):
            raise OmnibenchError(str(target.path), f"holds the input {inp.given} ({instead})")


def _refuse_existing(target: OutputTarget, real: Path, allowed: bool, option: str | None, hint: str) -> None:
    """Refuse a target of the wrong kind, below a file, or existing without leave to replace it."""
    where = str(target.path)
    advice = hint if option is None else f"use {option} to {'replace' if target.kind == 'file' else 'write into'} it"
    above = real.parent
    while not os.path.lexists(above) and above != above.parent:
        above = above.parent
    if not above.is_dir():
        raise OmnibenchError(where, f"cannot be created: {above} is not a folder")
    if target.kind == "file":
        if real.is_dir():
            raise OmnibenchError(where, f"is a folder, not a file for {target.what}")
        if os.path.lexists(target.path) and not allowed:
            raise OmnibenchError(where, f"already exists ({advice})")
        return
    if os.path.lexists(real) and not real.is_dir():
        raise OmnibenchError(where, f"is a file, not a folder for {target.what}")
    if real.is_dir() and not allowed and _holds_anything(real, where):
        if option is None:
            raise OmnibenchError(where, f"is a non-empty folder that is not {target.what} ({advice})")
        raise OmnibenchError(where, f"is a non-empty folder ({advice})")


def _holds_anything(folder: Path, where: str) -> bool:
    try:
        with os.scandir(folder) as entries:
            return any(True for _ in entries)
    except OSError as exc:
        raise OmnibenchError(where, f"cannot be read: {exc.strerror or exc}") from None
