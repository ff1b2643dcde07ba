"""omnibench: evaluation and benchmarking of moving-object detection and tracking with a 360-degree camera.

Public API
----------
run(config_or_path, **overrides)
    Run a config as ``omnibench run`` does and return the finished run.
open_run(run_dir)
    Load a finished run's typed results (metrics, tables as pandas) for notebooks.
"""

from __future__ import annotations

from typing import Any

from omnibench._version import __version__

__all__ = ["__version__", "open_run", "run"]


def run(config_or_path: Any, **overrides: Any):
    """Run a config (path, mapping or loaded config); see :func:`omnibench.api.run`."""
    from omnibench.api import run as _run

    return _run(config_or_path, **overrides)


def open_run(run_dir: Any):
    """Open a finished run directory; see :func:`omnibench.api.open_run`."""
    from omnibench.api import open_run as _open_run

    return _open_run(run_dir)
