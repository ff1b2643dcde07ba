"""The one error type that reaches users as a single line.

Every input problem (missing file, malformed annotation, bad config key, impossible
parameter) is raised as :class:`OmnibenchError` with *where* (a file path, optionally
with ``:line`` or ``frame N``, or a dotted config key) and *what* is wrong. The CLI
prints ``error: <where>: <what>`` to stderr and exits 2; ``--debug`` shows the
traceback.

An error of the operating system (permissions, a full disk, a file-size limit, a file
where a folder belongs) becomes one too, through :func:`os_error`: the path that failed
and a plain reason (:func:`os_reason`). When it hits a file or folder omnibench writes
(the cache, a run directory, an output file) it is a :class:`StorageError`, which stops
a run instead of failing one job (``docs/guarantees.md``, section 8).
"""

from __future__ import annotations

import difflib
import errno
import os
import types
import typing
from collections.abc import Iterable, Sequence
from typing import Any


class OmnibenchError(Exception):
    """A user-facing error with a location and a message.

    Parameters
    ----------
    where : str
        File path (``annotations/x.yaml``, ``clip.mp4 frame 17``, ``gt.txt:12``) or
        config key path (``detectors[0].params.gamma``).
    what : str
        What is wrong, in one sentence, without a trailing full stop.
    """

    def __init__(self, where: str, what: str) -> None:
        super().__init__(f"{where}: {what}")
        self.where = str(where)
        self.what = what

    def __reduce__(self) -> tuple[type[OmnibenchError], tuple[str, str]]:
        """Pickle by ``(where, what)``: a job's error crosses from a worker process to the runner whole."""
        return type(self), (self.where, self.what)

    def one_line(self) -> str:
        """Return the message as printed by the CLI (newlines folded; bytes of a path that are not UTF-8 shown
        as ``\\xNN`` escapes, so the line can always be printed)."""
        line = f"error: {self.where}: {self.what}".replace("\n", " ")
        return line.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")


class StorageError(OmnibenchError):
    """A file or folder omnibench writes could not be written (permissions, full disk, size limit, not a folder).

    Nothing else can be written there either, so a run stops with this one line rather than failing
    job after job; a job reading an input that the system refuses fails with a plain
    :class:`OmnibenchError` instead.
    """


#: Plain reasons for the errors of the file system a user can meet; others use the system's own text.
_REASONS: dict[int, str] = {
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied (operation not permitted)",
    errno.EROFS: "read-only file system",
    errno.ENOSPC: "no space left on device",
    errno.EDQUOT: "disk quota exceeded",
    errno.EFBIG: "file size limit exceeded",
    errno.EISDIR: "is a directory",
    errno.ENOTDIR: "not a folder",
    errno.EEXIST: "already exists",
    errno.ENOENT: "not found",
    errno.EBUSY: "busy (a mount point or in use)",
    errno.ETXTBSY: "busy (in use)",
    errno.ENAMETOOLONG: "name too long",
    errno.ELOOP: "too many levels of symbolic links",
    errno.EMFILE: "too many open files",
    errno.ENFILE: "too many open files in the system",
    errno.EIO: "input/output error",
    errno.ENOTEMPTY: "folder not empty",
    errno.EXDEV: "on another file system",
}


def os_reason(exc: OSError) -> str:
    """What an :class:`OSError` means, in a few plain words (``permission denied``, ``no space left on device``).

    A file where a folder belongs (``mkdir`` through a file: ``EEXIST`` or ``ENOTDIR``) reads
    ``not a folder``; an error the table does not know is the system's own text, lower case.
    """
    if isinstance(exc, FileExistsError) and exc.filename is not None and not os.path.isdir(exc.filename):
        return "not a folder" if os.path.exists(exc.filename) else "already exists"
    if exc.errno in _REASONS:
        return _REASONS[exc.errno]
    text = exc.strerror or str(exc) or type(exc).__name__
    return text[:1].lower() + text[1:]


def os_error(exc: OSError, where: str | os.PathLike[str] | None = None, doing: str = "",
             kind: type[OmnibenchError] = OmnibenchError) -> OmnibenchError:
    """The one-line error of an :class:`OSError`: ``where`` (default: the file the error names) and its reason.

    Parameters
    ----------
    exc : OSError
        The error the system raised.
    where : str or path, optional
        The path to name (a write's destination rather than its temporary file); default ``exc.filename``.
    doing : str
        What was being done, put before the reason (``cannot write the frame store``).
    kind : type
        :class:`OmnibenchError`, or :class:`StorageError` for a place omnibench writes.
    """
    if where is None:
        where = exc.filename if exc.filename is not None else "(unknown path)"
    reason = os_reason(exc)
    return kind(os.fsdecode(where), f"{doing}: {reason}" if doing else reason)


def did_you_mean(key: object, known: Iterable[str]) -> str:
    """`` (did you mean 'warmup_frames'?)`` for the closest of ``known`` to ``key``, or nothing."""
    close = difflib.get_close_matches(str(key), sorted(str(k) for k in known), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def unknown_key(key: object, known: Iterable[str]) -> str:
    """The *what* of an unknown key: ``unknown key (did you mean 'warmup_frames'?)``, or the keys there are.

    Parameters
    ----------
    key : object
        The key as written.
    known : iterable of str
        The keys accepted at that place.
    """
    names = sorted(str(k) for k in known)
    hint = did_you_mean(key, names)
    if hint:
        return f"unknown key{hint}"
    return f"unknown key (keys: {', '.join(names)})" if names else "unknown key"


def model_keys(model: Any, loc: Sequence[object]) -> list[str]:
    """The keys a pydantic model accepts at ``loc`` (a validation error's location, the unknown key last).

    The model's fields are followed along ``loc`` through lists, dicts, ``Optional`` and unions of models; an empty
    list when the place is not a model. Duck-typed on ``model_fields``, so this module imports no pydantic.
    """
    current: list[Any] = [model]
    for part in loc[:-1]:
        following: list[Any] = []
        for tp in _models_in(current):
            fields = getattr(tp, "model_fields", {})
            field = fields.get(part) if isinstance(part, str) else None
            if field is None:
                field = next((f for f in fields.values() if getattr(f, "alias", None) == part), None)
            if field is not None:
                following.append(field.annotation)
        if not following:  # a list index or a dict key: the element type
            following = [arg for tp in current for arg in _element_types(tp)]
        current = following
    return sorted({(getattr(f, "alias", None) or name) for tp in _models_in(current)
                   for name, f in getattr(tp, "model_fields", {}).items()})


def _models_in(types_: list[Any]) -> list[Any]:
    """The model classes among ``types_``, looking through ``Annotated``, ``Optional`` and unions."""
    out: list[Any] = []
    for tp in types_:
        origin = typing.get_origin(tp)
        if origin is typing.Annotated:
            out.extend(_models_in([typing.get_args(tp)[0]]))
        elif origin in (typing.Union, types.UnionType):
            out.extend(_models_in(list(typing.get_args(tp))))
        elif isinstance(tp, type) and hasattr(tp, "model_fields"):
            out.append(tp)
    return out


def _element_types(tp: Any) -> list[Any]:
    """The element types of a list, tuple or dict annotation (its values for a dict), through ``Optional``."""
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin is typing.Annotated:
        return _element_types(args[0])
    if origin in (list, tuple, set, frozenset, Sequence) and args:
        return [a for a in args if a is not Ellipsis]
    if origin is dict and len(args) == 2:
        return [args[1]]
    if origin in (typing.Union, types.UnionType):
        return [e for a in args for e in _element_types(a)]
    return []
