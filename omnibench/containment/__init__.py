"""Containment: what omnibench reads stays where it belongs, and what it records or shows cannot be turned
against the user.

Three small rules, each in its own module (``docs/guarantees.md``, Containment):

* :mod:`~omnibench.containment.variables`: ``${VAR}`` / ``${VAR:-default}`` references, expanded from the
  environment by one helper; a record keeps the reference, never the value.
* :mod:`~omnibench.containment.paths`: a name read from a file is a plain folder name, and a path read from a file
  lies under the folders it may point into.
* :mod:`~omnibench.containment.commands`: a command line shown to the user is shell-quoted.
"""

from __future__ import annotations

from omnibench.containment.commands import command_line
from omnibench.containment.paths import escapes, inside, plain_name, relative_inside
from omnibench.containment.variables import (
    VARIABLE,
    Reference,
    expand,
    expand_tree,
    references,
    settled,
    unchanged,
    written_tree,
)

__all__ = ["VARIABLE", "Reference", "command_line", "escapes", "expand", "expand_tree", "inside", "plain_name",
           "references", "relative_inside", "settled", "unchanged", "written_tree"]
