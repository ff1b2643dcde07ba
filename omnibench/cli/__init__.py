"""The ``omnibench`` command-line interface (typer), one module per command group.

:data:`app` is the Typer app (:mod:`omnibench.cli.root`) and :func:`main` the console
script (:mod:`omnibench.cli.entry`). Command modules: :mod:`~omnibench.cli.validate`
(``validate``), :mod:`~omnibench.cli.components` (``list``), :mod:`~omnibench.cli.run`
(``run``, ``sweep``), :mod:`~omnibench.cli.clips` (``clips inspect|convert|add``),
:mod:`~omnibench.cli.generate` (``generate``, ``generate-sheet``, ``generate-summary``),
:mod:`~omnibench.cli.evaluate` (``evaluate``), :mod:`~omnibench.cli.report` (``report``,
``compare``, ``render``), :mod:`~omnibench.cli.gate` (``baseline``, ``check``) and
:mod:`~omnibench.cli.trackers` (``tracker-head-on``). Importing the package is cheap: a
command's module is imported when the command is used (:mod:`omnibench.cli.lazy`), and each
command imports the library it needs when it runs.
"""

from omnibench.cli.entry import main
from omnibench.cli.root import app

__all__ = ["app", "main"]
