"""The one error type that reaches users as a single line.

Every input problem (missing file, malformed annotation, bad config key, impossible
parameter) is raised as :class:`OmnibenchError` with *where* (a file path, optionally
with ``:line`` or ``frame N``, or a dotted config key) and *what* is wrong. The CLI
prints ``error: <where>: <what>`` to stderr and exits 2; ``--debug`` shows the
traceback.
"""

from __future__ import annotations


class OmnibenchError(Exception):
    """A user-facing error with a location and a message.

    Parameters
    ----------
    where : str
        File path (``annotations/x.yaml``, ``clip.mp4 frame 17``, ``gt.txt:12``) or
        config key path (``detectors[0].params.gamma``).
    what : str
        What is wrong, in one sentence, without a trailing full stop.
    """

    def __init__(self, where: str, what: str) -> None:
        super().__init__(f"{where}: {what}")
        self.where = str(where)
        self.what = what

    def one_line(self) -> str:
        """Return the message as printed by the CLI (newlines folded; bytes of a path that are not UTF-8 shown
        as ``\\xNN`` escapes, so the line can always be printed)."""
        line = f"error: {self.where}: {self.what}".replace("\n", " ")
        return line.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
