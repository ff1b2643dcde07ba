"""The ``omnibench list`` command: registered components (detectors, trackers, metrics) and scene presets.

``omnibench list KIND`` shows every component of a kind with its parameters, ``omnibench list KIND NAME`` one of
them, and ``--json`` the same as JSON on standard output (a list, or one object with ``NAME``), for scripts.
Summaries and parameter descriptions come from the components' docstrings and are shown as plain text, their
reStructuredText markup taken out (:func:`omnibench.plaintext.plain_text`), in the table and in the JSON alike.
"""

from __future__ import annotations

import json
import math
from typing import Annotated, Any

import typer

from omnibench.errors import OmnibenchError, did_you_mean
from omnibench.plaintext import plain_text

#: What ``omnibench list`` can list.
LIST_KINDS: tuple[str, ...] = ("detectors", "trackers", "metrics", "presets")


def register(app: typer.Typer) -> None:
    """Add ``list`` to ``app``."""
    app.command("list")(list_components)


def list_components(
    kind: Annotated[str, typer.Argument(help="detectors, trackers, metrics or presets")],
    name: Annotated[str | None, typer.Argument(help="Show only this component or preset.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON (a list, or one object with NAME).")] = False,
) -> None:
    """List registered components with their one-line summary and parameters."""
    if kind not in LIST_KINDS:
        raise OmnibenchError(kind, f"unknown kind{did_you_mean(kind, LIST_KINDS)} (choose from {', '.join(LIST_KINDS)})")
    entries = _preset_entries() if kind == "presets" else _component_entries(kind)
    if name is not None:
        if name not in entries:
            raise OmnibenchError(f"list {kind} {name}", f"unknown {kind.removesuffix('s')} {name!r}"
                                 f"{did_you_mean(name, entries) or ' (known: ' + ', '.join(entries) + ')'}")
        entries = {name: entries[name]}
    if as_json:
        shown: Any = entries[name] if name is not None else list(entries.values())
        typer.echo(json.dumps(_plain(shown), indent=2, allow_nan=False))
    elif kind == "presets":
        _print_presets(entries)
    else:
        _print_components(entries)


def _component_entries(kind: str) -> dict[str, dict[str, Any]]:
    """Name -> the JSON form of each registered component of ``kind``: name, display name, summary, where it comes
    from (a built-in module or ``plugin <entry point value>``), method kind and parameters."""
    from omnibench import registry

    reg = {"detectors": registry.detectors, "trackers": registry.trackers, "metrics": registry.metrics}[kind]
    return {info.name: {
        "name": info.name,
        "display_name": info.display_name,
        "summary": plain_text(info.summary),
        "origin": info.origin,
        "method_kind": getattr(info.cls, "method_kind", None),
        "params": [{"name": p.name, "type": p.type_repr, "default": p.default, "description": plain_text(p.doc)}
                   for p in info.params],
    } for info in reg.infos()}


def _preset_entries() -> dict[str, dict[str, Any]]:
    from omnibench.clips.synth import presets

    return {name: {"name": name, "summary": plain_text(summary)} for name, summary in presets.describe().items()}


def _plain(value: Any) -> Any:
    """``value`` as JSON can hold it: tuples as lists, non-finite floats and other objects as their ``repr``."""
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else repr(value)
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    return repr(value)


def _print_presets(entries: dict[str, dict[str, Any]]) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table("preset", "summary", title="synthetic scene presets")
    for entry in entries.values():
        table.add_row(entry["name"], entry["summary"])
    Console(width=160).print(table)


def _print_components(entries: dict[str, dict[str, Any]]) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    console = Console(width=160)
    for entry in entries.values():
        shown = entry["display_name"] if entry["display_name"] != entry["name"] else ""
        plugin = f"  [dim]({escape(entry['origin'])})[/dim]" if entry["origin"].startswith("plugin ") else ""
        console.print(f"[bold]{escape(entry['name'])}[/bold]  {escape(shown)}{plugin}")
        console.print(f"  {escape(entry['summary'])}")
        if entry["params"]:
            table = Table("parameter", "type", "default", "description", show_edge=False, pad_edge=False)
            for p in entry["params"]:
                table.add_row(escape(p["name"]), escape(p["type"]), escape(repr(p["default"])),
                              escape(p["description"]))
            console.print(table)
        console.print()

