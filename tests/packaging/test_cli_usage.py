"""Command-line usage errors: a missing argument or option is a usage error, exit 2, never "internal"."""

from __future__ import annotations

import pytest
import typer

from omnibench.cli import app, main


def _commands_with_required_parameters() -> list[tuple[list[str], list[str]]]:
    """Every (sub)command path with the flags of its required parameters, read from the app itself."""
    found: list[tuple[list[str], list[str]]] = []

    def walk(command, path: list[str]) -> None:
        for name, sub in getattr(command, "commands", {}).items():
            walk(sub, [*path, name])
        required = [p for p in getattr(command, "params", []) if p.required]
        if path and required:
            found.append((path, [p.opts[0] if p.opts[0].startswith("-") else p.name for p in required]))

    walk(typer.main.get_command(app), [])
    return found


COMMANDS = _commands_with_required_parameters()


def test_the_app_has_commands_with_required_parameters():
    paths = [" ".join(path) for path, _ in COMMANDS]
    assert "generate" in paths and "list" in paths


@pytest.mark.parametrize(("path", "required"), COMMANDS, ids=[" ".join(p) for p, _ in COMMANDS])
def test_a_command_without_its_required_parameters_prints_usage_and_exits_2(path, required, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(list(path))
    err = capsys.readouterr().err
    assert exit_info.value.code == 2, err
    assert "internal" not in err
    assert err.splitlines()[0].startswith(f"Usage: omnibench {' '.join(path)}")
    last = err.strip().splitlines()[-1]
    assert last.startswith(f"error: omnibench {' '.join(path)}: Missing")
    assert any(name.strip("-").lower() in last.lower() for name in required), last


def test_generate_without_out_names_the_option(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["generate", "sunny"])
    err = capsys.readouterr().err
    assert exit_info.value.code == 2
    assert "Missing option '--out'" in err
    assert "internal" not in err


@pytest.mark.parametrize("argv", [["run", "--no-such-option"], ["no-such-command"],
                                  ["generate", "sunny", "--out", "x", "--seconds", "abc"]])
def test_other_usage_errors_exit_2_with_one_error_line(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    err = capsys.readouterr().err
    assert exit_info.value.code == 2
    assert [line for line in err.splitlines() if line.startswith("error: ")] == [err.strip().splitlines()[-1]]
    assert "Traceback" not in err
