"""The console script's entry point: run the app and turn every failure into one ``error:`` line.

Conventions every command follows: input problems print ONE line
``error: <file or key>: <what is wrong>`` to stderr and exit 2; ``--debug`` (anywhere
on the command line) shows the traceback instead. Usage errors (a missing or unknown
option or argument) print the command's usage line before that one line, also exit 2. An
error of the operating system that no command turned into its own line (permissions, a full
disk) is printed the same way, with the path it names and a plain reason, exit 2.
Only typer's public API is used (typer vendors its own click since 0.26, so ``click``
is not a dependency).
"""

from __future__ import annotations

import sys
import traceback

import typer

from omnibench.cli.root import app
from omnibench.errors import OmnibenchError, os_error


def _print_usage_error(exc: typer.TyperException, args: list[str]) -> None:
    """Print a command-line usage error: the command's usage line, then one ``error:`` line.

    ``exc.ctx`` (present on usage errors) knows the command whose usage to show; other
    Typer exceptions have only their message.
    """
    context = getattr(exc, "ctx", None)
    if context is not None:
        print(context.get_usage(), file=sys.stderr)
        where = context.command_path
    else:
        where = " ".join(["omnibench", *args[:1]])
    print(f"error: {where}: {exc.format_message()}", file=sys.stderr)


#: Exit code of a command stopped by Ctrl-C (128 + SIGINT).
INTERRUPTED = 130


def _interrupted() -> None:
    """Ctrl-C: the one line and its exit code (a run directory is left resumable: ``docs/guarantees.md``, section 8)."""
    print("error: interrupted", file=sys.stderr)
    sys.exit(INTERRUPTED)


def debug_anywhere(args: list[str]) -> tuple[list[str], bool]:
    """``args`` without ``--debug`` (wherever it stands before a ``--`` that ends the options), and whether it was
    there: ``omnibench run CONFIG --debug`` is ``omnibench --debug run CONFIG``."""
    end = args.index("--") if "--" in args else len(args)
    rest = [a for a in args[:end] if a != "--debug"] + args[end:]
    return rest, len(rest) < len(args)


def main(argv: list[str] | None = None) -> None:
    """Entry point of the console script: run the app, turning errors into one line and exit 2."""
    args, debug = debug_anywhere(list(sys.argv[1:] if argv is None else argv))
    try:
        code = app(args=["--debug", *args] if debug else args, prog_name="omnibench", standalone_mode=False)
        if code == INTERRUPTED:  # typer returns a KeyboardInterrupt (Ctrl-C) as this code, without a word
            _interrupted()
        if isinstance(code, int) and code != 0:
            sys.exit(code)
    except OmnibenchError as exc:
        if debug:
            traceback.print_exc()
        print(exc.one_line(), file=sys.stderr)
        sys.exit(2)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.TyperException as exc:  # usage errors: missing or bad options and arguments
        if debug:
            traceback.print_exc()
        _print_usage_error(exc, args)
        sys.exit(2)
    except (typer.Abort, KeyboardInterrupt):
        _interrupted()
    except OSError as exc:  # an error of the system no place above named: the path it names and a plain reason
        if debug:
            traceback.print_exc()
        where = exc.filename if exc.filename is not None else " ".join(["omnibench", *args[:1]])
        print(os_error(exc, where).one_line(), file=sys.stderr)
        sys.exit(2)
    except Exception as exc:  # an unexpected failure still gets one line unless --debug
        if debug:
            traceback.print_exc()
        else:
            print(f"error: internal: {type(exc).__name__}: {exc} (rerun with --debug for the traceback)", file=sys.stderr)
        sys.exit(1)
