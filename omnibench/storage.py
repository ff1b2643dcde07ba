"""Atomic file writes, and the one reader of YAML and of JSON files.

Each writer writes to a temporary file in the destination folder, flushes it to disk,
then renames it over the destination (``os.replace`` is atomic on POSIX), so a run
killed at any moment leaves no partial file behind (issue: run directory; resume).

:func:`read_yaml` and :func:`read_json` read every config, manifest, scene, rules,
annotation, metrics and run-directory file, so a missing file, a syntax error (with
its line) or binary content is the same one-line :class:`~omnibench.errors.OmnibenchError`
whatever the file. An error of the operating system while writing (permissions, a full disk, a
file-size limit, a file where a folder belongs, a destination that is a folder) is one
:class:`~omnibench.errors.StorageError` naming the destination, never its temporary file
(``docs/guarantees.md``, section 8).
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from omnibench.errors import OmnibenchError, StorageError, os_error

if TYPE_CHECKING:
    import pandas as pd


def safe_label(label: str) -> str:
    """A component label as it appears in file names (``omnibench.rundir``; checked unique by the config)."""
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in label)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()


def make_folder(path: str | Path) -> Path:
    """Create the folder ``path`` and its parents (nothing when it exists).

    Raises
    ------
    StorageError
        Naming the file in the way (``not a folder``), or the folder the system refused and why.
    """
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        blocked = next((p for p in (path, *path.parents) if p.exists() and not p.is_dir()), None)
        if blocked is not None:
            raise StorageError(str(blocked), "is a file, not a folder") from None
        raise os_error(exc, exc.filename if exc.filename is not None else path, kind=StorageError) from None
    return path


def atomic_write(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp_path)`` then move the temporary file onto ``path``.

    The file gets the permissions an ordinary ``open`` would give it (``0o666`` less the
    umask), not the private mode of the temporary file.

    Raises
    ------
    StorageError
        When ``path`` is a folder, or the system refuses the write (named by ``path``, the temporary file removed).
    """
    path = Path(path)
    if path.is_dir():
        raise StorageError(str(path), "is a directory (name a file to write)")
    make_folder(path.parent)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise os_error(exc, path.parent, kind=StorageError) from None
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        write(tmp_path)
        with open(tmp_path, "rb") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp_path, _FILE_MODE)
        os.replace(tmp_path, path)
    except BaseException as exc:
        with suppress(OSError):
            tmp_path.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise os_error(exc, path, kind=StorageError) from None
        raise
    return path


def _moved(where: str, tmp: Path | None, final: Path) -> str:
    """``where`` with the temporary folder ``tmp`` replaced by ``final`` (the path the user knows)."""
    if tmp is not None and (where == str(tmp) or where.startswith(str(tmp) + os.sep)):
        return str(final) + where[len(str(tmp)):]
    return where


@contextmanager
def writing(final: str | Path, tmp: str | Path | None = None) -> Iterator[None]:
    """Turn an OS error of the block (writing ``final``, through the temporary folder ``tmp``) into a StorageError.

    The error names the file that failed, with ``tmp`` replaced by ``final``; ``final`` itself when the
    system names no file (a full disk seen by ``write``).
    """
    final = Path(final)
    tmp_path = Path(tmp) if tmp is not None else None
    try:
        yield
    except StorageError as exc:
        moved = _moved(exc.where, tmp_path, final)
        if moved == exc.where:
            raise
        raise StorageError(moved, exc.what) from None
    except OSError as exc:
        where = _moved(os.fsdecode(exc.filename), tmp_path, final) if exc.filename is not None else str(final)
        raise os_error(exc, where, kind=StorageError) from None


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Atomically write bytes."""
    return atomic_write(path, lambda p: p.write_bytes(data))


#: Files :func:`write_many` syncs at once (each waits mostly for the disk to confirm its ``fsync``; the file
#: system commits the syncs waiting together in one go).
WRITE_THREADS = 32
#: Files :func:`write_many` holds open at once (written, then synced together, then moved into place).
WRITE_BATCH = 256


def write_many(files: Iterable[tuple[str | Path, bytes]]) -> list[Path]:
    """Atomically write many small files (each as :func:`write_bytes`), syncing them together.

    Every file is written to a temporary file beside it, synced and moved into place as :func:`write_bytes` does,
    so each is whole or absent. They go by batches of :data:`WRITE_BATCH`: each batch's files are written, then
    synced :data:`WRITE_THREADS` at a time (a file's ``fsync`` waits for the disk and not for the processor, and
    syncs waiting together are committed together: a report's gallery crops), then moved into place in order.

    Returns
    -------
    list of Path
        The paths, in the order given.

    Raises
    ------
    StorageError
        The first file (in the order given) that could not be written; the files before it are written, the
        others left out (no temporary file stays).
    """
    items = [(Path(path), data) for path, data in files]
    if len(items) < 2:
        return [write_bytes(path, data) for path, data in items]
    folders: set[Path] = set()
    for start in range(0, len(items), WRITE_BATCH):
        _write_batch(items[start:start + WRITE_BATCH], folders)
    return [path for path, _ in items]


def _write_batch(items: list[tuple[Path, bytes]], folders: set[Path]) -> None:
    """:func:`write_many` of at most :data:`WRITE_BATCH` files (``folders``: those known to exist)."""
    from concurrent.futures import ThreadPoolExecutor

    made: list[tuple[int, Path, Path]] = []  # (open descriptor, temporary file, final path)
    error: BaseException | None = None
    try:
        for path, data in items:
            try:
                made.append(_unsynced(path, data, folders))
            except StorageError as exc:
                error = exc
                break
        with ThreadPoolExecutor(min(WRITE_THREADS, max(1, len(made)))) as pool:
            synced = list(pool.map(_sync, [fd for fd, _, _ in made]))
        while made:
            fd, tmp, path = made.pop(0)
            os.close(fd)
            try:
                failed = synced.pop(0)
                if failed is not None:
                    raise failed
                os.replace(tmp, path)
            except OSError as exc:
                with suppress(OSError):
                    tmp.unlink(missing_ok=True)
                error = os_error(exc, path, kind=StorageError)
                break
    finally:
        for fd, tmp, _ in made:
            with suppress(OSError):
                os.close(fd)
            with suppress(OSError):
                tmp.unlink(missing_ok=True)
    if error is not None:
        raise error


def _unsynced(path: Path, data: bytes, folders: set[Path]) -> tuple[int, Path, Path]:
    """A temporary file beside ``path`` holding ``data`` (with the final mode), still open and not yet synced."""
    if path.is_dir():
        raise StorageError(str(path), "is a directory (name a file to write)")
    if path.parent not in folders:
        make_folder(path.parent)
        folders.add(path.parent)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise os_error(exc, path.parent, kind=StorageError) from None
    try:
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]
        os.fchmod(fd, _FILE_MODE)
    except OSError as exc:
        os.close(fd)
        with suppress(OSError):
            os.unlink(tmp)
        raise os_error(exc, path, kind=StorageError) from None
    return fd, Path(tmp), path


def _sync(fd: int) -> OSError | None:
    """``fsync`` of an open file; its error, None when it succeeded."""
    try:
        os.fsync(fd)
    except OSError as exc:
        return exc
    return None


def write_text(path: str | Path, text: str) -> Path:
    """Atomically write UTF-8 text."""
    return write_bytes(path, text.encode("utf-8"))


def write_json(path: str | Path, obj: Any) -> Path:
    """Atomically write JSON (sorted keys, indented, NaN written as null)."""
    return write_text(path, json_text(obj) + "\n")


def json_text(obj: Any) -> str:
    """``obj`` as :func:`write_json` writes it: ``json.dumps`` of its plain values (NaN and infinities as null, NumPy
    scalars as Python ones, paths as strings), 2-space indent, sorted keys.

    The text of ``json.dumps(..., indent=2, sort_keys=True)``, made by one recursive walk instead of the standard
    library's generator-based indented encoder (several times slower on a run's ``metrics.json``); a value of a type
    it does not know takes the standard library's path, so that its error is the same.
    """
    out: list[str] = []
    try:
        _encode(obj, "\n", out)
    except _Unknown:
        return json.dumps(_jsonable(obj), indent=2, sort_keys=True, allow_nan=False)
    return "".join(out)


class _Unknown(Exception):
    """A value :func:`json_text`'s walk leaves to ``json.dumps``."""


def _encode(obj: Any, newline: str, out: list[str]) -> None:
    """Append the indented JSON of ``obj`` to ``out``; ``newline`` is a line break and the indent of ``obj``'s line."""
    kind = type(obj)
    if kind is str:
        out.append(_string(obj))
    elif kind is float:
        out.append(float.__repr__(obj) if obj - obj == 0.0 else "null")  # NaN and infinities give NaN
    elif kind is int:
        out.append(int.__repr__(obj))
    elif kind is bool:
        out.append("true" if obj else "false")
    elif obj is None:
        out.append("null")
    elif kind is dict:
        if not obj:
            out.append("{}")
            return
        plain = {str(k): v for k, v in obj.items()}
        inner = newline + "  "
        lead = "{" + inner
        for key in sorted(plain):
            out.append(lead)
            out.append(_string(key))
            out.append(": ")
            _encode(plain[key], inner, out)
            lead = "," + inner
        out.append(newline + "}")
    elif kind is list or kind is tuple:
        if not obj:
            out.append("[]")
            return
        inner = newline + "  "
        lead = "[" + inner
        for value in obj:
            out.append(lead)
            _encode(value, inner, out)
            lead = "," + inner
        out.append(newline + "]")
    else:
        _encode_other(obj, newline, out)


def _encode_other(obj: Any, newline: str, out: list[str]) -> None:
    """:func:`_encode` of the values that are not exactly a JSON type: NumPy scalars, paths, subclasses."""
    import numpy as np

    if isinstance(obj, np.generic):
        obj = obj.item()
        if type(obj) in (str, float, int, bool) or obj is None:
            _encode(obj, newline, out)
            return
    if isinstance(obj, Path):
        out.append(_string(str(obj)))
    elif isinstance(obj, dict):
        _encode(dict(obj), newline, out)
    elif isinstance(obj, list | tuple):
        _encode(list(obj), newline, out)
    elif isinstance(obj, str):
        out.append(_string(obj))
    elif isinstance(obj, bool):
        out.append("true" if obj else "false")
    elif isinstance(obj, int):
        out.append(int.__repr__(obj))
    elif isinstance(obj, float):
        out.append(float.__repr__(obj) if obj - obj == 0.0 else "null")
    else:
        raise _Unknown


_string = json.encoder.encode_basestring_ascii


def write_parquet(path: str | Path, df: pd.DataFrame) -> Path:
    """Atomically write a DataFrame as Parquet (pyarrow, no index)."""
    return atomic_write(path, lambda p: df.to_parquet(p, engine="pyarrow", index=False))


def _jsonable(obj: Any) -> Any:
    import math

    import numpy as np

    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def read_text(path: str | Path, kind: str = "file") -> str:
    """The text of ``path``; a missing file (``<kind> not found``) or binary content is an OmnibenchError."""
    path = Path(path)
    if not path.is_file():
        raise OmnibenchError(str(path), f"{kind} not found")
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise OmnibenchError(str(path), "not a text file") from None
    except OSError as exc:
        raise os_error(exc, path) from None


class _DuplicateKey(Exception):
    def __init__(self, key: Any, first: int, second: int) -> None:
        super().__init__(key)
        self.key, self.first, self.second = key, first, second


class _UniqueKeyLoader(yaml.SafeLoader):
    """The safe loader, refusing a mapping that repeats a key (YAML itself keeps the last one silently)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                first = seen.get(key)
            except TypeError:  # an unhashable key: the base loader reports it
                continue
            line = key_node.start_mark.line + 1
            if first is not None:
                raise _DuplicateKey(key, first, line)
            seen[key] = line
        return super().construct_mapping(node, deep=deep)


class _BinaryValue(Exception):
    def __init__(self, line: int) -> None:
        super().__init__(line)
        self.line = line


def _refuse_binary(loader: yaml.SafeLoader, node: yaml.Node) -> None:
    """A ``!!binary`` value: no omnibench YAML file holds bytes (they would pass for text or numbers)."""
    raise _BinaryValue(node.start_mark.line + 1)


_UniqueKeyLoader.add_constructor("tag:yaml.org,2002:binary", _refuse_binary)


#: Most values a YAML file may expand to (aliases counted each time they are used): refuses alias bombs.
MAX_YAML_VALUES = 1_000_000


def _count_values(data: Any, limit: int) -> int:
    """Values of ``data`` with aliases expanded, counting stops just past ``limit`` (so it is cheap on a bomb)."""
    count, stack = 0, [data]
    while stack and count <= limit:
        item = stack.pop()
        count += 1
        if isinstance(item, dict):
            stack.extend(item.values())
            count += len(item)
        elif isinstance(item, list):
            stack.extend(item)
    return count


def read_yaml(path: str | Path, kind: str = "file") -> Any:
    """Parse a YAML file; a missing file, a syntax error (``<path>:<line>``), a key given twice in one mapping
    (both lines named), aliases expanding past :data:`MAX_YAML_VALUES` values, a ``!!binary`` value or binary
    content is an OmnibenchError."""
    text = read_text(path, kind)
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 (a SafeLoader subclass)
    except _DuplicateKey as dup:
        raise OmnibenchError(f"{path}:{dup.second}", f"duplicate key {dup.key!r} (lines {dup.first} and "
                                                     f"{dup.second}; YAML would keep only the last)") from None
    except _BinaryValue as binary:
        raise OmnibenchError(f"{path}:{binary.line}", "a !!binary value is not allowed (write the value as text or "
                                                      "a number)") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f":{mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise OmnibenchError(f"{path}{line}", f"YAML syntax error: {problem}") from None
    if _count_values(data, MAX_YAML_VALUES) > MAX_YAML_VALUES:
        raise OmnibenchError(str(path), f"expands to more than {MAX_YAML_VALUES} values through its aliases (refused)")
    return data


def read_json(path: str | Path, kind: str = "file") -> Any:
    """Parse a JSON file; a missing file, a syntax error (``<path>:<line>``) or binary content is an OmnibenchError."""
    text = read_text(path, kind)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise OmnibenchError(f"{path}:{exc.lineno}", f"malformed JSON: {exc.msg} (column {exc.colno})") from None
