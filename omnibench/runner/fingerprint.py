"""A fingerprint of the code that computes jobs, part of every job identity (``docs/internals.md``, Runner).

The job cache must never hand back results of code that has since changed: a detector,
tracker or metric edited between two runs of the same config would otherwise be
"reused" and a regression gate (``omnibench check``) would pass on stale numbers. The
fingerprint is a SHA-256 over the paths and contents of the package's Python sources,
leaving out the parts that cannot change a job's output: reports, the gate, the command
line and the console's progress and summary, the synthetic-scene renderer (clips are keyed by their own
``GENERATOR_VERSION``) and the sweeps (a point's parameters are part of its job
identity; the sweep table, fronts and operating points are read from finished runs).
Components loaded from other packages (entry points) are not covered: bump their
version, or run with ``--force``.
"""

from __future__ import annotations

import hashlib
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
