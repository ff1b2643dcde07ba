"""The ``--overwrite`` option of the commands that write a file or folder the user names (docs/guarantees.md,
Outputs never replace what is not theirs): without it an existing output is refused in one line, with it the
output is replaced; one of the command's inputs is refused either way (:mod:`omnibench.outputs`)."""

from __future__ import annotations

from typing import Any

import typer

from omnibench.outputs import OVERWRITE


def overwrite_option(replaces: str) -> Any:
    """The ``--overwrite`` option, its help saying what it replaces (``an existing baseline file``)."""
    return typer.Option(OVERWRITE, help=f"Replace {replaces}; never one of the command's inputs.")
