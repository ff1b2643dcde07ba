"""How the help pages of the ``omnibench`` app are written: no type on switches; the top-level page as plain text.

Typer's help panels print a value type beside every option; a switch (``--force``,
``--help``) takes no value, so the type shown there would be ``<bool>``, which reads as
if the switch wanted one. :class:`SwitchesWithoutTypeGroup` blanks the shown type of every
switch of the commands it resolves, and of their own ``--help``. Options that take a value
keep their type (``<int>``, ``<path>``). :func:`write_plain_help` writes a page as plain text
(usage, description, options, commands) without Typer's rich formatting, which takes longer to
import than the rest of ``omnibench --help`` together.
"""

from __future__ import annotations

import textwrap
from typing import Any

import typer
import typer.core


def _blank_switch_types(command: Any, ctx: Any) -> None:
    """Show no type beside the switches of ``command``, its ``--help`` and its subcommands'."""
    options = [p for p in command.params if isinstance(p, typer.core.TyperOption)]
    help_option = command.get_help_option(ctx)
    if help_option is not None:
        options.append(help_option)
    for option in options:
        if option.is_flag and option.metavar is None:
            option.metavar = ""
    for sub in getattr(command, "commands", {}).values():
        _blank_switch_types(sub, ctx)


class SwitchesWithoutTypeGroup(typer.core.TyperGroup):
    """A Typer group whose help pages show no ``<bool>`` type on switches (module docstring)."""

    def format_help(self, ctx: Any, formatter: Any) -> None:
        """Blank the switches' types of this group, then write its help page."""
        _blank_switch_types(self, ctx)
        super().format_help(ctx, formatter)

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        """The subcommand ``cmd_name`` (None if unknown), its switches' types blanked."""
        command = super().get_command(ctx, cmd_name)
        if command is not None:
            _blank_switch_types(command, ctx)
        return command


def write_plain_help(command: Any, ctx: Any, formatter: Any) -> None:
    """Write ``command``'s help page into ``formatter`` as plain text: usage, description, options, commands.

    The sections are the command's own ``format_*`` methods (a group's ``format_options`` writes its
    ``Commands`` too); nothing here imports rich.
    """
    command.format_usage(ctx, formatter)
    command.format_help_text(ctx, formatter)
    command.format_options(ctx, formatter)
    command.format_epilog(ctx, formatter)


def write_rows(formatter: Any, rows: list[tuple[str, str]], spacing: int = 2) -> None:
    """Write ``(name, text)`` rows as a definition list, each text whole and wrapped at spaces only.

    A summary is never cut short, and a hyphenated word (``dual-fisheye``) stays on one line.
    """
    first = max(len(name) for name, _ in rows) + spacing
    indent = formatter.current_indent
    width = max(formatter.width - indent - first, 20)
    for name, text in rows:
        lines = textwrap.wrap(text, width, break_on_hyphens=False, break_long_words=False) or [""]
        formatter.write(f"{'':>{indent}}{name:<{first}}{lines[0]}\n")
        for line in lines[1:]:
            formatter.write(f"{'':>{indent + first}}{line}\n")
