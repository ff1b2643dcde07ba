"""The plugin components of a run and whether their code changed since the last run (``docs/plugins.md``).

A detector, tracker or metric family of another package is part of its jobs' identities through the fingerprint
of its package's sources (:func:`omnibench.runner.fingerprint.component_fingerprint`), so an edited plugin is
never served from the cache. To say so, the runner keeps each plugin's last fingerprint in the cache
(``$OMNIBENCH_CACHE/plugins/``, one small record per component) and prints one line for each plugin whose code
changed since then: its jobs are the ones computed again.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from omnibench import storage
from omnibench.errors import OmnibenchError
from omnibench.runner.fingerprint import component_fingerprint
from omnibench.runner.plan import digest

#: Version of the record layout; a record of another version is not read.
RECORD_VERSION = 1


@dataclass(frozen=True)
class PluginPrint:
    """The fingerprint of one plugin component.

    Parameters
    ----------
    kind : str
        ``detector``, ``tracker`` or ``metric``.
    name : str
        Its registered name.
    module : str
        The module that defines its class.
    sha256 : str
        The fingerprint of its package's sources.
    """

    kind: str
    name: str
    module: str
    sha256: str


def plugin_prints(detectors: list[str], trackers: list[str]) -> list[PluginPrint]:
    """The plugins among the named detectors and trackers, and every registered metric family from a plugin."""
    from omnibench import registry

    wanted: list[tuple[str, Any, str]] = [("detector", registry.detectors, n) for n in dict.fromkeys(detectors)]
    wanted += [("tracker", registry.trackers, n) for n in dict.fromkeys(trackers)]
    wanted += [("metric", registry.metrics, n) for n in registry.metrics.names()]
    out = []
    for kind, reg, name in wanted:
        cls = reg.get(name).cls
        sha = component_fingerprint(cls)
        if sha is not None:
            out.append(PluginPrint(kind, name, cls.__module__, sha))
    return out


def changed_plugins(prints: list[PluginPrint], store: Path) -> list[str]:
    """One line for each of ``prints`` whose code changed since the fingerprint kept in ``store``; keep the new ones.

    A plugin seen for the first time has nothing to compare with and gives no line.
    """
    lines = []
    for p in prints:
        record = store / f"{digest([p.kind, p.name])[:20]}.json"
        old = _kept(record)
        if old is not None and old != p.sha256:
            lines.append(f"plugin {p.kind} {p.name!r} ({p.module}): its code changed since the last run; "
                         "its jobs are computed again")
        if old != p.sha256:
            _keep(record, p)
    return lines


def _kept(record: Path) -> str | None:
    """The fingerprint kept in ``record``; None when it is missing or unreadable."""
    if not record.is_file():
        return None
    try:
        doc = storage.read_json(record, "plugin fingerprint")
        return str(doc["sha256"]) if doc.get("version") == RECORD_VERSION else None
    except (OmnibenchError, AttributeError, KeyError, TypeError):
        return None


def _keep(record: Path, p: PluginPrint) -> None:
    try:
        record.parent.mkdir(parents=True, exist_ok=True)
        doc = {"version": RECORD_VERSION, "kind": p.kind, "name": p.name, "module": p.module, "sha256": p.sha256}
        storage.write_text(record, json.dumps(doc, separators=(",", ":")) + "\n")
    except OSError as exc:
        raise OmnibenchError(str(record), f"cannot keep the plugin fingerprint ({exc.strerror or exc})") from None
