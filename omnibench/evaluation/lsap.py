"""SciPy's linear assignment solver, loaded without the rest of ``scipy.optimize``.

``scipy.optimize.linear_sum_assignment`` is a function of the compiled module ``scipy.optimize._lsap``; importing
it through ``scipy.optimize`` loads the whole optimisation package first (linear programming, linear algebra,
FFT: about half a second, more than scoring a 20k-row MOTChallenge file takes). :func:`linear_sum_assignment`
loads that compiled module alone, and falls back to the ordinary import when the module is not where SciPy keeps
it. It is the same function either way, so assignments are identical (``docs/internals.md``, Command line).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from functools import lru_cache
from typing import Any

import numpy as np

_MODULE = "scipy.optimize._lsap"


def linear_sum_assignment(cost: np.ndarray, maximize: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """``scipy.optimize.linear_sum_assignment(cost, maximize)``: the rows and columns of a minimum-cost assignment."""
    rows, cols = _solver()(cost, maximize)
    return rows, cols


@lru_cache(maxsize=1)
def _solver() -> Callable[..., Any]:
    module = sys.modules.get(_MODULE)
    if module is None:
        try:
            module = _load_alone()
        except (ImportError, OSError, AttributeError):
            import scipy.optimize

            module = scipy.optimize
    found: Callable[..., Any] = module.linear_sum_assignment
    return found


def _load_alone() -> Any:
    """``scipy.optimize._lsap`` loaded from its file, without running ``scipy/optimize/__init__.py``."""
    import importlib.machinery
    import importlib.util
    from pathlib import Path

    import scipy

    folder = Path(scipy.__file__).parent / "optimize"
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = folder / f"_lsap{suffix}"
        if path.is_file():
            loader = importlib.machinery.ExtensionFileLoader(_MODULE, str(path))
            spec = importlib.util.spec_from_file_location(_MODULE, path, loader=loader)
            if spec is None:
                break
            module = importlib.util.module_from_spec(spec)
            loader.exec_module(module)
            return module
    raise ImportError(f"{_MODULE} not found beside scipy")
