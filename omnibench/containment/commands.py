"""Command lines shown to the user (reports, messages), shell-quoted so that copying one runs what it says.

A value pasted into a suggested command (a clip id, a label, a path) may hold spaces or shell syntax
(``x; touch PWNED #``); :func:`command_line` quotes every word with :func:`shlex.quote`, so
``shlex.split`` of the line gives the words back.
"""

from __future__ import annotations

import shlex

__all__ = ["command_line"]


def command_line(*words: str) -> str:
    """The words as one POSIX shell command line, each quoted when it needs to be.

    Parameters
    ----------
    *words : str
        The program and its arguments (placeholders such as ``RUN_DIR`` stay as they are).

    Returns
    -------
    str
        A line that ``shlex.split`` turns back into ``words``.
    """
    return " ".join(shlex.quote(str(w)) for w in words)
