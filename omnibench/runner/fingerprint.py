"""A fingerprint of the code that computes jobs, part of every job identity (``docs/internals.md``, Runner).

The job cache must never hand back results of code that has since changed: a detector,
tracker or metric edited between two runs of the same config would otherwise be
"reused" and a regression gate (``omnibench check``) would pass on stale numbers. The
fingerprint is a SHA-256 over the paths and contents of the package's Python sources,
leaving out the parts that cannot change a job's output: reports, the gate, the command
line and the console's progress and summary, the synthetic-scene renderer (clips are keyed by their own
``GENERATOR_VERSION``) and the sweeps (a point's parameters are part of its job
identity; the sweep table, fronts and operating points are read from finished runs).

A component of another package (a plugin arriving through an entry point, ``docs/plugins.md``) is fingerprinted
the same way by :func:`component_fingerprint`: a SHA-256 over the Python sources of the top-level package that
defines its class (the module file alone for a top-level module), which the identities of its jobs include.
"""

from __future__ import annotations

import hashlib
import sys
from functools import lru_cache
from pathlib import Path

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
#: Sources (relative to the package root, POSIX paths) that never change a job's output.
EXCLUDED_PREFIXES: tuple[str, ...] = ("reporting/", "gate/", "clips/synth/", "sweeps/", "runner/summary.py",
                                      "runner/progress.py", "cli/")


def code_fingerprint(root: Path | None = None) -> str:
    """SHA-256 (hex) of the job-relevant sources under ``root`` (default: the installed package, read once)."""
    return _package_fingerprint() if root is None else _hash_sources(Path(root))


@lru_cache(maxsize=1)
def _package_fingerprint() -> str:
    return _hash_sources(PACKAGE_ROOT)


def _hash_sources(root: Path) -> str:
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        if rel.startswith(EXCLUDED_PREFIXES):
            continue
        h.update(rel.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def component_fingerprint(cls: type) -> str | None:
    """SHA-256 (hex) of the sources of the package that defines ``cls``; None for a class of omnibench itself
    (:func:`code_fingerprint` covers it) or one without a source file.

    The package is the top-level package of ``cls.__module__`` (every folder of its ``__path__``), so a plugin's
    detector is fingerprinted with the helpers it imports from its own package; a top-level module is its file.
    """
    top = cls.__module__.split(".")[0]
    module = sys.modules.get(top)
    if module is None:
        return None
    folders = [Path(p).resolve() for p in getattr(module, "__path__", [])]
    file = getattr(module, "__file__", None)
    if not folders and file is None:
        return None
    roots = tuple(str(p) for p in folders) if folders else (str(Path(file).resolve()),)
    if any(Path(r) == PACKAGE_ROOT or Path(r).is_relative_to(PACKAGE_ROOT) for r in roots):
        return None
    return _sources_fingerprint(roots)


@lru_cache(maxsize=64)
def _sources_fingerprint(roots: tuple[str, ...]) -> str:
    """SHA-256 over the ``*.py`` files of ``roots`` (folders, or one file), by path relative to their root."""
    h = hashlib.sha256()
    for root in roots:
        base = Path(root)
        files = [base] if base.is_file() else sorted(base.rglob("*.py"))
        for path in files:
            rel = path.name if path == base else path.relative_to(base).as_posix()
            h.update(rel.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()
