"""``${VAR}`` and ``${VAR:-default}`` references, expanded from the environment by one helper.

Configs and clip manifests may take values from the environment (a data root, a host name, a token). The value
is used for running, never recorded: a run records the text as written (``docs/guarantees.md``, Containment),
and whoever reads the record again (``omnibench run --resume``, a report) expands it again from the environment
of that moment.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, replace
from typing import Any

__all__ = ["VARIABLE", "Reference", "expand", "expand_tree", "references", "settled", "unchanged", "written_tree"]

#: A key path into a tree of mappings and lists: mapping keys and list indices.
KeyPath = tuple[str | int, ...]

#: A reference: ``${NAME}`` or ``${NAME:-default}`` (group 1 the name, group 2 the default or None).
VARIABLE = re.compile(r"\$\{([A-Za-z_][A-Za-z0-9_]*)(?::-(.*?))?\}")


def references(text: str) -> list[str]:
    """The names of the variables ``text`` refers to, in order (repeats kept)."""
    return [m.group(1) for m in VARIABLE.finditer(text)]


def expand(text: str, missing: Callable[[str], str], *, empty_is_unset: bool = False,
           environ: Mapping[str, str] | None = None) -> str:
    """``text`` with every reference replaced by its variable's value.

    Parameters
    ----------
    text : str
        The text as written.
    missing : callable
        ``missing(name)`` for a variable that is unset and has no default: raises the caller's one-line error
        (or returns the text to put in its place).
    empty_is_unset : bool
        An empty value counts as unset (default: an empty value is used, except where a default is given).
    environ : mapping, optional
        Where values come from (default: ``os.environ``).

    Returns
    -------
    str
        The expanded text; ``${VAR:-default}`` gives ``default`` when ``VAR`` is unset or empty.
    """
    env = os.environ if environ is None else environ

    def one(m: re.Match[str]) -> str:
        name, default = m.group(1), m.group(2)
        value = env.get(name)
        if value is None or (value == "" and (default is not None or empty_is_unset)):
            return default if default is not None else missing(name)
        return value

    return VARIABLE.sub(one, text)


@dataclass(frozen=True)
class Reference:
    """A value of a tree (a config) that came from the environment.

    Parameters
    ----------
    key : tuple of str and int
        Where it is: mapping keys and list indices from the top.
    text : str
        The text as written (``${VAR}`` kept).
    value : object
        The value it gave there, in the form of the tree it is compared with (the expanded text until
        :func:`settled` puts the validated value in its place).
    """

    key: KeyPath
    text: str
    value: Any = None


def expand_tree(node: Any, missing: Callable[[str, str], str], where: str = "", key: KeyPath = (),
                **options: Any) -> tuple[Any, tuple[Reference, ...]]:
    """A copy of a tree of mappings and lists with every string expanded (:func:`expand`), and where it was.

    Parameters
    ----------
    node : object
        The tree (a parsed YAML or JSON document).
    missing : callable
        ``missing(where, name)`` for an unset variable without default; ``where`` is the dotted key path
        (``clips[0].path``).
    where, key : str and tuple
        The key path of ``node`` (dotted text for messages, and as a :data:`KeyPath`).
    **options
        Passed on to :func:`expand` (``empty_is_unset``, ``environ``).

    Returns
    -------
    (object, tuple of Reference)
        The expanded tree, and a :class:`Reference` for every string that held a reference.
    """
    if isinstance(node, dict):
        out: dict[Any, Any] = {}
        found: list[Reference] = []
        for k, v in node.items():
            out[k], refs = expand_tree(v, missing, f"{where}.{k}" if where else str(k), (*key, k), **options)
            found.extend(refs)
        return out, tuple(found)
    if isinstance(node, list):
        items, found = [], []
        for i, v in enumerate(node):
            item, refs = expand_tree(v, missing, f"{where}[{i}]", (*key, i), **options)
            items.append(item)
            found.extend(refs)
        return items, tuple(found)
    if isinstance(node, str) and VARIABLE.search(node):
        value = expand(node, lambda name: missing(where, name), **options)
        return value, (Reference(key, node, value),)
    return node, ()


_ABSENT = object()


def _leaf(tree: Any, key: KeyPath) -> Any:
    for part in key:
        if isinstance(tree, dict) and part in tree:
            tree = tree[part]
        elif isinstance(tree, list) and isinstance(part, int) and 0 <= part < len(tree):
            tree = tree[part]
        else:
            return _ABSENT
    return tree


def settled(tree: Any, refs: Iterable[Reference]) -> tuple[Reference, ...]:
    """``refs`` with each value read from ``tree`` (a validated tree: numbers parsed, defaults filled); a reference
    whose key ``tree`` does not have is dropped."""
    out = []
    for ref in refs:
        value = _leaf(tree, ref.key)
        if value is not _ABSENT:
            out.append(replace(ref, value=value))
    return tuple(out)


def unchanged(tree: Any, refs: Iterable[Reference]) -> tuple[Reference, ...]:
    """The references of ``refs`` whose value ``tree`` still holds at their key (a tree derived from another)."""
    return tuple(ref for ref in refs if _leaf(tree, ref.key) == ref.value)


def written_tree(tree: Any, refs: Iterable[Reference]) -> Any:
    """A copy of ``tree`` with the value of every reference it still holds put back as its text as written."""
    table = {ref.key: ref for ref in refs}

    def walk(node: Any, key: KeyPath) -> Any:
        ref = table.get(key)
        if ref is not None and key and node == ref.value:
            return ref.text
        if isinstance(node, dict):
            return {k: walk(v, (*key, k)) for k, v in node.items()}
        if isinstance(node, list):
            return [walk(v, (*key, i)) for i, v in enumerate(node)]
        return node

    return walk(tree, ())
