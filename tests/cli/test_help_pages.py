"""Every ``--help`` page of the command line reads as plain help: no ``<bool>`` on switches, no reStructuredText, no
internal references, and every argument and option says what it is."""

from __future__ import annotations

import re

import click
import pytest
import typer
from typer.testing import CliRunner

from omnibench.cli import app
from tests.foundation.test_no_internal_references import INTERNAL

#: Markup a help page must not show (and the references of :data:`INTERNAL`).
MARKUP = re.compile(r"<bool>|``|:[a-z]+:`|`[^`]+`_")


def _commands(command: click.Command, path: tuple[str, ...] = ()) -> list[tuple[tuple[str, ...], click.Command]]:
    out = [(path, command)]
    for name, sub in sorted(getattr(command, "commands", {}).items()):
        out += _commands(sub, (*path, name))
    return out


COMMANDS = _commands(typer.main.get_command(app))


def test_the_walk_finds_every_command():
    names = {" ".join(p) for p, _ in COMMANDS}
    assert {"", "run", "sweep", "list", "check", "clips add", "render", "evaluate", "generate-summary"} <= names
    assert len(COMMANDS) >= 20


@pytest.mark.parametrize(("path", "command"), COMMANDS, ids=[" ".join(p) or "omnibench" for p, _ in COMMANDS])
def test_help_page_is_plain_and_says_what_every_parameter_does(path, command):
    result = CliRunner().invoke(app, [*path, "--help"], terminal_width=200)
    assert result.exit_code == 0, result.output
    page = result.output
    assert not MARKUP.findall(page) and not INTERNAL.findall(page), (MARKUP.findall(page), INTERNAL.findall(page))
    assert (command.help or "").strip(), path  # the command's own line
    for param in command.params:
        text = getattr(param, "help", None) or ""
        assert len(text.strip()) >= 8, (path, param.name)  # a word or two at least, not empty
        assert not MARKUP.search(text) and not INTERNAL.search(text), (path, param.name, text)
    for name, sub in getattr(command, "commands", {}).items():
        assert (sub.help or sub.short_help or "").strip(), (path, name)
