"""The ``EvaluationSettings`` the type checker sees has the bases the composed model has, in the same order."""

from __future__ import annotations

import ast
import inspect

import omnibench.evaluation.settings as settings_mod
from omnibench.evaluation.settings import EvaluationSettings


def _static_bases() -> list[str]:
    """Base names of the ``class EvaluationSettings`` declared under ``if TYPE_CHECKING:``."""
    for node in ast.parse(inspect.getsource(settings_mod)).body:
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            for stmt in node.body:
                if isinstance(stmt, ast.ClassDef) and stmt.name == "EvaluationSettings":
                    return [ast.unparse(b) for b in stmt.bases]
    raise AssertionError("no static EvaluationSettings under TYPE_CHECKING")


def test_the_static_settings_class_has_the_composed_bases():
    assert _static_bases() == [b.__name__ for b in EvaluationSettings.__bases__]
