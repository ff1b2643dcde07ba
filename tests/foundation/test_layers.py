"""The package import graph, read from the source (function-level and type-checking imports included), has no
cycle and never imports from a higher layer (docs/internals.md, Layers)."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

import omnibench

ROOT = Path(omnibench.__file__).parent

#: The layers, lowest first; a module imports only from its own layer or lower ones. Each entry lists module
#: prefixes; the command line (``omnibench.cli`` and every module below it) is the top layer.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("omnibench._version", "omnibench.errors", "omnibench._lazy", "omnibench.plaintext"),
    ("omnibench.containment",),
    ("omnibench.storage", "omnibench.outputs", "omnibench.registry", "omnibench.manifest", "omnibench.shared_parameters"),
    ("omnibench.camera",),
    ("omnibench.clips",),
    ("omnibench.detectors",),
    ("omnibench.classifiers",),
    ("omnibench.trackers",),
    ("omnibench.records",),
    ("omnibench.evaluation",),
    ("omnibench.paper",),
    ("omnibench.sweeps",),
    ("omnibench.config",),
    ("omnibench.rundir",),
    ("omnibench.runner",),
    ("omnibench.reporting",),
    ("omnibench.gate",),
    ("omnibench.api", "omnibench.cli", "omnibench.__main__", "omnibench"),
)


def module_name(path: Path) -> str:
    parts = ["omnibench", *path.relative_to(ROOT).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(ROOT.rglob("*.py"))}


def layer_of(module: str) -> int:
    best = None
    for index, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and (best is None or len(prefix) > best[1]):
                best = (index, len(prefix))
    assert best is not None, f"{module} is in no layer: add it to LAYERS"
    return best[0]


def imported_modules(module: str, path: Path) -> set[str]:
    """The omnibench modules ``module`` imports anywhere in its file."""
    out: set[str] = set()
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("omnibench"))
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join([*package.split(".")[: len(package.split(".")) - node.level + 1], *filter(None, [base])])
            if not base.startswith("omnibench"):
                continue
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                out.add(sub if sub in MODULES else base)
    out.discard(module)
    return out


GRAPH = {m: imported_modules(m, p) for m, p in MODULES.items()}


@pytest.mark.parametrize("package", sorted(m for m, p in MODULES.items() if p.name == "__init__.py"))
def test_every_package_names_its_public_face(package):
    module = importlib.import_module(package)
    assert isinstance(getattr(module, "__all__", None), list), f"{package} has no __all__"
    for name in module.__all__:
        assert getattr(module, name) is not None, (package, name)


def test_every_module_has_a_layer():
    for module in MODULES:
        layer_of(module)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_import_from_a_higher_layer(module):
    upward = sorted(t for t in GRAPH[module] if layer_of(t) > layer_of(module))
    assert not upward, f"{module} (layer {layer_of(module)}) imports from higher layers: {upward}"


def package_of(module: str) -> str:
    """The unit of the cycle check: the top-level package or module (``omnibench.evaluation``, ``omnibench.config``)."""
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 1 else module


def test_no_cycle_between_packages():
    edges: dict[str, set[str]] = {}
    for module, targets in GRAPH.items():
        src = package_of(module)
        edges.setdefault(src, set()).update(package_of(t) for t in targets if package_of(t) != src)
    cycle = _find_cycle(edges)
    assert cycle is None, f"import cycle between packages: {' -> '.join(cycle)}"


def test_no_cycle_between_modules_of_a_package():
    edges = {m: {t for t in ts if t in MODULES and not MODULES[t].name == "__init__.py"} for m, ts in GRAPH.items()
             if MODULES[m].name != "__init__.py"}
    cycle = _find_cycle(edges)
    assert cycle is None, f"import cycle between modules: {' -> '.join(cycle)}"


def test_the_checker_sees_function_level_and_upward_imports(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text("def f():\n    from omnibench.reporting.report import build_report\n")
    assert "omnibench.reporting.report" in imported_modules("omnibench.camera.probe", probe)
    assert layer_of("omnibench.reporting.report") > layer_of("omnibench.camera.probe")
    assert _find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) is not None
    assert _find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def _find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if state.get(nxt) is None:
                found = visit(nxt)
                if found:
                    return found
        state[node] = 2
        stack.pop()
        return None

    for node in sorted(edges):
        if state.get(node) is None:
            found = visit(node)
            if found:
                return found
    return None
