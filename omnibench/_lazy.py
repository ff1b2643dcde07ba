"""Public faces of packages: names a package offers, imported from their modules on first use (as scikit-image does).

A package ``__init__`` lists what it offers as ``{name: module}`` and gets ``__all__``,
a module ``__getattr__`` and ``__dir__``; nothing is imported until a name is used, so a
package's face costs nothing and cannot create an import cycle.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def attach(package: str, names: Mapping[str, str]) -> tuple[list[str], Callable[[str], Any], Callable[[], list[str]]]:
    """``(__all__, __getattr__, __dir__)`` of ``package`` offering ``names`` (name -> module below the package)."""

    def __getattr__(name: str) -> Any:
        if name not in names:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(f"{package}.{names[name]}"), name)

    def __dir__() -> list[str]:
        return sorted(names)

    return sorted(names), __getattr__, __dir__
