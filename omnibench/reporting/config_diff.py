"""The parameters that differ between two runs' stored configs, by dotted key path (what ``omnibench compare`` opens with).

Each run directory keeps its config as written (``manifest.json``, ``${VAR}`` texts kept). The
two mappings are walked together: mappings by key (``evaluation.bootstrap``), lists by position
(``detectors[0].params.var_threshold``); a key one config sets and the other leaves out shows
as ``(not set)`` on that side (the component's default then applies). The keys that decide the
numbers come first (detectors, trackers, sweep, evaluation, paper roles, robustness, clips), then
those that do not (name, description, report, executor, output).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

#: Shown for a key that one config does not set.
NOT_SET = "(not set)"
#: Top-level sections in the order their differences are listed; other keys follow in config order.
SECTION_ORDER = ("detectors", "trackers", "sweep", "evaluation", "paper_roles", "robustness", "clips")
#: Top-level keys that change no number of a run; their differences are listed last.
BOOKKEEPING = ("name", "description", "report", "executor", "output")


@dataclass(frozen=True, slots=True)
class ConfigChange:
    """One parameter that differs: its dotted key path and its value in each run (as text)."""

    key: str
    old: str
    new: str

    def text(self) -> str:
        """``key: old -> new``."""
        return f"{self.key}: {self.old} -> {self.new}"


_MISSING = object()


def config_diff(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[ConfigChange]:
    """Every leaf value that differs between two config mappings (module docstring for the order)."""
    changes: list[tuple[str, str, ConfigChange]] = []
    for top in _keys(old, new):
        for key, a, b in _walk(top, old.get(top, _MISSING), new.get(top, _MISSING)):
            changes.append((top, key, ConfigChange(key, _text(a), _text(b))))
    order = {name: i for i, name in enumerate(SECTION_ORDER)}
    first_seen = {top: i for i, top in enumerate(dict.fromkeys(t for t, _, _ in changes))}

    def rank(item: tuple[str, str, ConfigChange]) -> tuple[int, int]:
        top = item[0]
        group = 2 if top in BOOKKEEPING else 0 if top in order else 1
        return group, order.get(top, len(order) + first_seen[top])

    return [c for _, _, c in sorted(changes, key=rank)]


def _keys(a: Mapping[str, Any], b: Mapping[str, Any]) -> list[str]:
    return list(dict.fromkeys([*map(str, a), *map(str, b)]))


def _walk(path: str, a: Any, b: Any) -> list[tuple[str, Any, Any]]:
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        return [leaf for k in _keys(a, b) for leaf in _walk(f"{path}.{k}", a.get(k, _MISSING), b.get(k, _MISSING))]
    if isinstance(a, Mapping) and b is _MISSING:
        return [leaf for k in a for leaf in _walk(f"{path}.{k}", a[k], _MISSING)] or [(path, a, b)]
    if isinstance(b, Mapping) and a is _MISSING:
        return [leaf for k in b for leaf in _walk(f"{path}.{k}", _MISSING, b[k])] or [(path, a, b)]
    if isinstance(a, list) and isinstance(b, list):
        return [leaf for i in range(max(len(a), len(b)))
                for leaf in _walk(f"{path}[{i}]", a[i] if i < len(a) else _MISSING, b[i] if i < len(b) else _MISSING)]
    if a is _MISSING and b is _MISSING:
        return []
    if a is not _MISSING and b is not _MISSING and type(a) is type(b) and a == b:
        return []
    return [(path, a, b)]


def _text(value: Any) -> str:
    if value is _MISSING:
        return NOT_SET
    if isinstance(value, str):
        return value
    return json.dumps(value, sort_keys=True, default=str)
