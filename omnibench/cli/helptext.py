"""The command group class of the ``omnibench`` app: help pages without a type on switches.

Typer's help panels print a value type beside every option; a switch (``--force``,
``--help``) takes no value, so the type shown there would be ``<bool>``, which reads as
if the switch wanted one. :class:`SwitchesWithoutTypeGroup` blanks the shown type of every
switch of the commands it resolves, and of their own ``--help``. Options that take a value
keep their type (``<int>``, ``<path>``).
"""

from __future__ import annotations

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
