"""The root group imports a command's module only when the command is used, and its table says what they register.

``omnibench --help`` and ``--version`` read the command table of :mod:`omnibench.cli.root` alone: these tests keep
that table equal to what the command modules register (names, order, summaries), check that the top-level help
lists every command with its whole summary, and, in fresh interpreters (the probe of ``tests/cli/test_startup.py``),
that the top-level pages import no command module, nor rich or pydantic.
"""

from __future__ import annotations

import json
import re

import pytest
import typer
from typer.testing import CliRunner

from omnibench.cli import app
from omnibench.cli.lazy import CommandEntry, LazyCommands, load_module_commands
from omnibench.cli.root import COMMANDS
from tests.cli.test_startup import PROBE, _python

#: The modules of omnibench.cli that register commands.
COMMAND_MODULES = sorted({entry.module for entry in COMMANDS})


def _summary(command: typer.core.TyperCommand | typer.core.TyperGroup) -> str:
    """The first paragraph of a command's help, on one line (what a help page lists beside its name)."""
    first = (command.short_help or command.help or "").strip().split("\n\n")[0]
    return " ".join(first.split())


@pytest.mark.parametrize("module", COMMAND_MODULES)
def test_the_table_names_what_each_module_registers_in_order_with_its_summary(module):
    registered = load_module_commands(module)
    listed = [entry for entry in COMMANDS if entry.module == module]
    assert [entry.name for entry in listed] == list(registered)
    for entry in listed:
        assert entry.summary == _summary(registered[entry.name]), entry.name


def test_every_command_appears_once():
    names = [entry.name for entry in COMMANDS]
    assert len(names) == len(set(names)) == 16


def test_the_top_level_help_lists_every_command_with_its_whole_summary():
    result = CliRunner().invoke(app, ["--help"], terminal_width=80)
    assert result.exit_code == 0, result.output
    page = " ".join(result.output.split())
    for entry in COMMANDS:
        assert f" {entry.name} {entry.summary}" in page, entry.name
    assert "..." not in page.split("Commands:")[1]  # no summary cut short
    assert not re.search(r"[╭│╰]", result.output)  # plain text, not rich's panels
    listed = re.findall(r"^  (\S+)  ", result.output.split("Commands:")[1], flags=re.MULTILINE)
    assert listed == [entry.name for entry in COMMANDS]  # in the table's order


def test_a_command_page_and_an_unknown_command_still_resolve():
    runner = CliRunner()
    page = runner.invoke(app, ["sweep", "--help"], terminal_width=200)
    assert page.exit_code == 0 and "--workers" in page.output and "sweep: section" in page.output
    unknown = runner.invoke(app, ["runn"])
    assert unknown.exit_code == 2 and "Did you mean 'run'?" in unknown.output


def test_the_lazy_mapping_names_commands_without_building_them():
    entries = (CommandEntry("validate", "validate", "x"), CommandEntry("baseline", "gate", "y"),
               CommandEntry("check", "gate", "z"))
    commands = LazyCommands(entries)
    assert list(commands) == ["validate", "baseline", "check"] and len(commands) == 3
    assert "check" in commands and "run" not in commands and commands.get("run") is None
    assert commands["check"].name == "check"
    with pytest.raises(KeyError):
        commands["run"]
    del commands["validate"]
    assert list(commands) == ["baseline", "check"]


def test_a_table_entry_its_module_does_not_register_is_an_error():
    commands = LazyCommands((CommandEntry("nonesuch", "gate", "x"),))
    with pytest.raises(LookupError, match="registers no command 'nonesuch'"):
        commands["nonesuch"]


#: Prints, as JSON, which command modules and which of rich and pydantic are loaded after each argument list.
LOADED = PROBE.replace("typer.main.get_command(omnibench.cli.app)\n", "")
WATCHED = ("rich", "pydantic", *(f"omnibench.cli.{module}" for module in COMMAND_MODULES))


def test_the_top_level_pages_import_no_command_module_nor_rich_or_pydantic():
    argvs = [["--version"], ["--help"], []]
    done = _python("-c", LOADED.format(heavy=WATCHED, argvs=argvs))
    assert done.returncode == 0, done.stderr
    loaded = json.loads(done.stdout.strip().splitlines()[-1])
    assert loaded == {"import": [], "--version": [], "--help": [], "": []}


def test_a_command_imports_its_own_module_only():
    done = _python("-c", LOADED.format(heavy=WATCHED, argvs=[["run", "--help"]]))
    assert done.returncode == 0, done.stderr
    loaded = json.loads(done.stdout.strip().splitlines()[-1])
    assert [m for m in loaded["run --help"] if m.startswith("omnibench.cli.")] == ["omnibench.cli.run"]
