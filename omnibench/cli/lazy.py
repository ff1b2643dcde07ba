"""The root command group that imports a command's module only when the command is used.

The root app knows each command by a :class:`CommandEntry`: its name, the module of this
package that registers it (``register(app)``) and its one-line summary. ``omnibench --help``
and ``omnibench --version`` read only this table, so they import no command module (and so
none of what the command modules import); ``omnibench run ...`` imports
:mod:`omnibench.cli.run` alone. :class:`LazyCommands` is the group's mapping of commands:
its names come from the table, a command is built on first access, together with the other
commands of its module. The top-level help page is plain text (:mod:`omnibench.cli.helptext`),
the command pages keep Typer's formatting.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, MutableMapping
from dataclasses import dataclass
from typing import Any, ClassVar

import typer
import typer.core
import typer.main

from omnibench.cli.helptext import SwitchesWithoutTypeGroup, write_plain_help, write_rows


@dataclass(frozen=True)
class CommandEntry:
    """One command of the root app, known without importing its module.

    Attributes
    ----------
    name : str
        The command's name on the command line (``generate-sheet``).
    module : str
        The module of :mod:`omnibench.cli` whose ``register(app)`` adds it (``generate``).
    summary : str
        Its one-line summary, the first line of its help (``tests/cli/test_lazy_commands.py`` keeps the two equal).
    """

    name: str
    module: str
    summary: str


def load_module_commands(module: str) -> dict[str, Any]:
    """The click commands that ``omnibench.cli.<module>``'s ``register(app)`` adds to an app, by name."""
    registering = importlib.import_module(f"omnibench.cli.{module}")
    app = typer.Typer(add_completion=False)
    registering.register(app)
    return dict(typer.main.get_group(app).commands)


class LazyCommands(MutableMapping[str, Any]):
    """The commands of a group, named by ``entries`` and built from their module on first access.

    Iteration and ``len`` read the table only; getting a command imports its module and builds
    every command of that module. Commands added later (``add_command``) are kept as given.

    Parameters
    ----------
    entries : tuple of CommandEntry
        The commands, in the order the help page lists them.
    """

    def __init__(self, entries: tuple[CommandEntry, ...]) -> None:
        self._modules = {entry.name: entry.module for entry in entries}
        self._names = [entry.name for entry in entries]
        self._loaded: dict[str, Any] = {}

    def __getitem__(self, name: str) -> Any:
        if name not in self._loaded:
            if name not in self._modules:
                raise KeyError(name)
            module = self._modules[name]
            built = load_module_commands(module)
            for other, entry_module in self._modules.items():
                if entry_module == module and other in built:
                    self._loaded.setdefault(other, built[other])
            if name not in self._loaded:
                raise LookupError(f"omnibench.cli.{module} registers no command {name!r}")
        return self._loaded[name]

    def __setitem__(self, name: str, command: Any) -> None:
        if name not in self._names:
            self._names.append(name)
        self._loaded[name] = command

    def __delitem__(self, name: str) -> None:
        if name not in self._names:
            raise KeyError(name)
        self._names.remove(name)
        self._modules.pop(name, None)
        self._loaded.pop(name, None)

    def __contains__(self, name: object) -> bool:
        return name in self._names

    def __iter__(self) -> Iterator[str]:
        return iter(list(self._names))

    def __len__(self) -> int:
        return len(self._names)


class LazyGroup(SwitchesWithoutTypeGroup):
    """A root group whose commands are listed by :attr:`entries` and imported on use (module docstring).

    Subclasses set :attr:`entries`; its help page is plain text with each command's full summary.
    """

    #: The commands of the group, in the order of its help page.
    entries: ClassVar[tuple[CommandEntry, ...]] = ()

    def __init__(self, **attrs: Any) -> None:
        super().__init__(**attrs)
        given = dict(self.commands)
        self.commands = LazyCommands(self.entries)
        for name, command in given.items():
            self.commands[name] = command

    def format_help(self, ctx: Any, formatter: Any) -> None:
        """Write the group's help page as plain text, from the table alone (no command module is imported)."""
        write_plain_help(self, ctx, formatter)

    def format_commands(self, ctx: Any, formatter: Any) -> None:
        """Write the ``Commands`` section: every command with its whole summary, wrapped (never cut short)."""
        summaries = {entry.name: entry.summary for entry in self.entries}
        rows = [(name, summaries.get(name) or self.commands[name].get_short_help_str(limit=1000))
                for name in self.commands]
        if rows:
            with formatter.section("Commands"):
                write_rows(formatter, rows)
