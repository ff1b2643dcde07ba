"""Every third-party import of ``omnibench/`` is a declared dependency of the install that runs it.

The base install (``pip install omnibench``, what ``make run`` does) must bring everything that base code imports;
an extra's packages may only be imported by the code path that needs the extra, inside a function, so the base
install never touches them. A test environment pulls in more than the base install (the ``dev`` and ``dask``
extras bring ``click``, for example), so a green suite proves nothing by itself: this test reads the declarations.
"""

from __future__ import annotations

import ast
import functools
import re
import sys
import tomllib
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "omnibench"

# The code paths that may use an extra: module paths (relative to the repository) -> the extras they may use.
# Their imports of an extra's packages must sit inside a function (the optional path), never at module level.
OPTIONAL_CODE_PATHS: dict[str, set[str]] = {
    "omnibench/runner/executors.py": {"dask"},
}


@dataclass(frozen=True)
class Import:
    module: str  # repository-relative path of the importing module
    line: int
    name: str  # top-level imported name
    module_level: bool


def _normalise(distribution: str) -> str:
    return re.sub(r"[-_.]+", "-", distribution).lower()


def _requirement(spec: str) -> tuple[str, set[str], str]:
    """(normalised name, requested extras, version specifier) of a PEP 508 requirement string."""
    match = re.match(r"\s*([A-Za-z0-9][A-Za-z0-9._-]*)\s*(?:\[([^\]]*)\])?\s*([^;]*)", spec)
    assert match, f"unreadable requirement {spec!r}"
    extras = {e.strip() for e in (match.group(2) or "").split(",") if e.strip()}
    return _normalise(match.group(1)), extras, match.group(3).strip()


def _declared_by(spec: str) -> set[str]:
    """The distributions a requirement declares: itself and what its requested extras add (``dask[distributed]``)."""
    name, extras, _ = _requirement(spec)
    declared = {name}
    for sub in metadata.requires(name) or []:
        marker = sub.split(";", 1)[1] if ";" in sub else ""
        if any(re.search(rf"extra\s*==\s*['\"]{re.escape(extra)}['\"]", marker) for extra in extras):
            declared.add(_requirement(sub)[0])
    return declared


def _project() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]


def _declared() -> dict[str, set[str]]:
    """Declared distributions per install: ``"base"`` and every extra (an extra's install includes the base)."""
    project = _project()
    base = set().union(*(_declared_by(spec) for spec in project["dependencies"]))
    declared = {"base": base}
    for extra, specs in project.get("optional-dependencies", {}).items():
        declared[extra] = base | set().union(*(_declared_by(spec) for spec in specs))
    return declared


def _imports(path: Path, relative: str) -> list[Import]:
    """Absolute imports of a module, with whether each runs at import time (module level, not in a function)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    in_function: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            in_function.update(id(child) for child in ast.walk(node) if child is not node)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        for name in names:
            found.append(Import(relative, node.lineno, name.split(".")[0], id(node) not in in_function))
    return found


def _package_modules() -> dict[str, Path]:
    """Every module of ``omnibench/`` by its repository-relative path."""
    return {str(path.relative_to(ROOT)): path for path in sorted(PACKAGE.rglob("*.py"))}


def _third_party_imports(modules: dict[str, Path]) -> list[Import]:
    return [imp for relative, path in modules.items() for imp in _imports(path, relative)
            if imp.name not in sys.stdlib_module_names and imp.name != "omnibench"]


@functools.cache
def _installed_distributions() -> dict[str, list[str]]:
    return metadata.packages_distributions()


def _distributions_of(name: str) -> set[str]:
    return {_normalise(d) for d in _installed_distributions().get(name, [])}


def undeclared_imports(modules: dict[str, Path]) -> list[str]:
    """One line per import that the install running it would not bring (empty when all is declared)."""
    declared = _declared()
    problems = []
    for imp in _third_party_imports(modules):
        distributions = _distributions_of(imp.name)
        where = f"{imp.module}:{imp.line}: import {imp.name}"
        if not distributions:
            problems.append(f"{where}: no installed distribution provides it")
            continue
        if distributions & declared["base"]:
            continue
        extras = OPTIONAL_CODE_PATHS.get(imp.module, set())
        allowed = [extra for extra in extras if distributions & declared[extra]]
        if not allowed:
            problems.append(f"{where}: {', '.join(sorted(distributions))} is not a declared dependency of the base "
                            f"install{' or of the extras ' + ', '.join(sorted(extras)) if extras else ''}")
        elif imp.module_level:
            problems.append(f"{where}: comes only with the extra {allowed[0]}, so it must be imported inside the "
                            f"function that needs it, not at module level")
    return problems


def test_every_third_party_import_is_declared_for_its_code_path():
    assert undeclared_imports(_package_modules()) == []


def test_the_scan_sees_imports_at_module_and_function_level():
    imports = {(imp.name, imp.module_level) for imp in _third_party_imports(_package_modules())}
    assert ("numpy", True) in imports and ("typer", True) in imports
    assert ("distributed", False) in imports  # the dask executor's optional path


def test_an_undeclared_import_is_reported_with_module_and_line(tmp_path):
    """Known answer: a module importing a package that only the dev extra brings fails the check."""
    probe = tmp_path / "probe.py"
    probe.write_text("def f():\n    return 1\n\n\nimport tabulate  # dev-only\n")
    problems = undeclared_imports({"omnibench/probe.py": probe})
    assert problems == ["omnibench/probe.py:5: import tabulate: tabulate is not a declared dependency "
                        "of the base install"]


def test_an_extra_package_at_module_level_is_reported(tmp_path, monkeypatch):
    monkeypatch.setitem(OPTIONAL_CODE_PATHS, "omnibench/probe.py", {"dask"})
    probe = tmp_path / "probe.py"
    probe.write_text("import distributed\n\n\ndef f():\n    import dask\n")
    problems = undeclared_imports({"omnibench/probe.py": probe})
    assert problems == ["omnibench/probe.py:1: import distributed: comes only with the extra dask, so it must "
                        "be imported inside the function that needs it, not at module level"]


@pytest.mark.parametrize("install", ["dependencies", "dask", "dev"])
def test_every_declared_dependency_has_a_lower_bound_and_a_pin(install):
    project = _project()
    specs = project["dependencies"] if install == "dependencies" else project["optional-dependencies"][install]
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        if "==" in line and not line.startswith("#"):
            name, version = line.split("==", 1)
            pins[_normalise(name)] = version.strip()
    for spec in specs:
        name, _, bound = _requirement(spec)
        assert ">=" in bound, f"pyproject.toml: {spec}: give a lower bound"
        assert name in pins, f"constraints.txt: {name} is declared but not pinned"
        lower = bound.split(">=", 1)[1].split(",")[0].strip()
        assert _version_key(pins[name]) >= _version_key(lower), f"constraints.txt pins {name}=={pins[name]} below {spec}"


def _version_key(version: str) -> tuple[int, ...]:
    return tuple(int(part) for part in re.findall(r"\d+", version)[:4])
