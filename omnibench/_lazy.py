"""Public faces of packages: names a package offers, imported from their modules on first use (as scikit-image does).

A package ``__init__`` lists what it offers, module by module
(``attach(__name__, seam="Box iou", erp="erp_to_lonlat")``), and gets ``__all__``, a
module ``__getattr__`` and ``__dir__``; nothing is imported until a name is used, so a
package's face costs nothing and cannot create an import cycle. The type checker does not run
``attach``: the ``__init__`` imports the same names under ``if TYPE_CHECKING:`` (``from .seam import Box
as Box``), and calls ``attach`` in its ``else`` branch, so a name the package does not offer is an error
(``docs/internals.md``).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any


def attach(package: str, **modules: str) -> tuple[list[str], Callable[[str], Any], Callable[[], list[str]]]:
    """``(__all__, __getattr__, __dir__)`` of ``package``; ``modules`` maps a module below it to its names (spaced)."""
    names = {name: module for module, listed in modules.items() for name in listed.split()}

    def __getattr__(name: str) -> Any:
        if name not in names:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(f"{package}.{names[name]}"), name)

    def __dir__() -> list[str]:
        return sorted(names)

    return sorted(names), __getattr__, __dir__
