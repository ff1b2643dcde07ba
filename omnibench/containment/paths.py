"""Names and paths read from files, kept inside the folders they may point into.

A run directory's ``jobs.json`` names job folders, a clip manifest names its data, an annotation names its
frames: each of these is a value someone else may have written. :func:`plain_name` accepts a folder name only
(no separator, no ``..``); :func:`relative_inside` a relative path that does not climb out of its base;
:func:`inside` and :func:`escapes` say whether a path lies under one of some folders.

:func:`inside` compares normalised absolute paths (``..`` folded, symbolic links not followed), so a dataset
reached through a link the user made stays readable; ``strict=True`` resolves links first, for folders that
omnibench itself writes (a run directory's ``jobs/``), where no link is expected.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path, PurePosixPath, PureWindowsPath

__all__ = ["escapes", "inside", "plain_name", "relative_inside"]


def plain_name(value: object) -> bool:
    """True when ``value`` is a string naming one folder entry: not empty, not ``.`` or ``..``, no ``/``, ``\\``
    or NUL."""
    return (isinstance(value, str) and value not in ("", ".", "..")
            and not any(c in value for c in ("/", "\\", "\0")))


def relative_inside(value: object) -> bool:
    """True when ``value`` is a relative path (POSIX or Windows spelling) without ``..`` parts and without NUL."""
    if not isinstance(value, str) or not value or "\0" in value:
        return False
    posix, windows = PurePosixPath(value), PureWindowsPath(value)
    if posix.is_absolute() or windows.is_absolute() or windows.drive or windows.root:
        return False
    return ".." not in posix.parts and ".." not in windows.parts


def _normal(path: str | Path, strict: bool) -> str:
    return os.path.realpath(path) if strict else os.path.abspath(path)


def inside(path: str | Path, root: str | Path, *, strict: bool = False) -> bool:
    """True when ``path`` is ``root`` or lies under it.

    Parameters
    ----------
    path, root : str or Path
        Relative paths are taken from the current folder.
    strict : bool
        Resolve symbolic links of both first (default: compare the normalised paths, ``..`` folded).
    """
    p, r = _normal(path, strict), _normal(root, strict)
    try:
        return os.path.commonpath([p, r]) == r
    except ValueError:  # another drive (Windows), or a mix of absolute and relative
        return False


def escapes(path: str | Path, roots: Iterable[str | Path]) -> bool:
    """True when ``path`` lies under none of ``roots``."""
    return not any(inside(path, r) for r in roots)
