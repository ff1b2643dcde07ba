"""A lazily loaded package face (``omnibench/_lazy.py``) offers at run time exactly the names its
``if TYPE_CHECKING:`` block imports for the type checker, each from the module it is loaded from."""

from __future__ import annotations

import ast
import importlib
import pkgutil
from pathlib import Path

import pytest

import omnibench

ROOT = Path(omnibench.__file__).parent


def _package(path: Path) -> str:
    return ".".join(["omnibench", *path.parent.relative_to(ROOT).parts])


def _faces() -> dict[str, Path]:
    """Packages whose ``__init__`` calls ``attach``."""
    return {_package(p): p for p in sorted(ROOT.rglob("__init__.py")) if "attach(" in p.read_text(encoding="utf-8")}


def static_names(path: Path) -> dict[str, str]:
    """``name -> module`` of the ``from module import name as name`` imports under ``if TYPE_CHECKING:``."""
    out: dict[str, str] = {}
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            for stmt in node.body:
                assert isinstance(stmt, ast.ImportFrom) and stmt.module, ast.unparse(stmt)
                for alias in stmt.names:
                    assert alias.asname == alias.name, f"{path}: {ast.unparse(stmt)} is not an explicit re-export"
                    out[alias.name] = stmt.module
    return out


#: Faces not given their block yet (packages outside the strict list of pyproject.toml's [tool.mypy]).
PENDING: set[str] = set()


@pytest.mark.parametrize("package", sorted(set(_faces()) - PENDING))
def test_the_type_checking_block_names_what_attach_offers(package):
    names = static_names(_faces()[package])
    module = importlib.import_module(package)
    assert sorted(names) == module.__all__
    for name, source in names.items():
        assert getattr(module, name) is getattr(importlib.import_module(source), name), (package, name, source)


@pytest.mark.parametrize("package", sorted(_faces()))
def test_no_face_offers_the_name_of_a_module_of_its_package(package):
    """Importing a submodule binds its name on the package, so such a name would mean the function or the module
    depending on what was imported before."""
    module = importlib.import_module(package)
    submodules = {info.name for info in pkgutil.iter_modules(module.__path__)}
    assert not set(module.__all__) & submodules


def test_the_reader_sees_a_block(tmp_path):
    probe = tmp_path / "__init__.py"
    probe.write_text("if TYPE_CHECKING:\n    from omnibench.camera.seam import Box as Box\n")
    assert static_names(probe) == {"Box": "omnibench.camera.seam"}
