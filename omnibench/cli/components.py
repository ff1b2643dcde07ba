"""The ``omnibench list`` command: registered components (detectors, trackers, metrics) and scene presets."""

from __future__ import annotations

from typing import Annotated

import typer

from omnibench.errors import OmnibenchError

#: What ``omnibench list`` can list.
LIST_KINDS: tuple[str, ...] = ("detectors", "trackers", "metrics", "presets")


def register(app: typer.Typer) -> None:
    """Add ``list`` to ``app``."""
    app.command("list")(list_components)


def list_components(
    kind: Annotated[str, typer.Argument(help="detectors, trackers, metrics or presets")],
) -> None:
    """List registered components with their one-line summary and parameters."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    from omnibench import registry

    if kind not in LIST_KINDS:
        raise OmnibenchError(kind, f"unknown kind (choose from {', '.join(LIST_KINDS)})")
    console = Console(width=160)
    if kind == "presets":
        from omnibench.clips.synth import presets

        table = Table("preset", "summary", title="synthetic scene presets")
        for name, summary in presets.describe().items():
            table.add_row(name, summary)
        console.print(table)
        return
    reg = {"detectors": registry.detectors, "trackers": registry.trackers, "metrics": registry.metrics}[kind]
    for info in reg.infos():
        shown = info.display_name if info.display_name != info.name else ""
        console.print(f"[bold]{escape(info.name)}[/bold]  {escape(shown)}")
        console.print(f"  {escape(info.summary)}")
        if info.params:
            table = Table("parameter", "type", "default", "description", show_edge=False, pad_edge=False)
            for p in info.params:
                table.add_row(escape(p.name), escape(p.type_repr), escape(repr(p.default)), escape(p.doc))
            console.print(table)
        console.print()
