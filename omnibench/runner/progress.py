"""Progress of a run: rich bars on a terminal, plain log lines elsewhere (CI), nothing with ``--quiet``.

On a TTY there is an overall bar and one bar per running job (frames of the job's total, frames/s, ETA; a clip
being generated counts the frames of the clip). When standard error is not a terminal, each finished job prints
one line with its frame rate, so CI logs show steady progress without control characters. Phases without frames
(combining the evaluations, writing the report) print one line per step (:meth:`RunProgress.step`).

Over the whole run, :attr:`RunProgress.estimate` (:class:`~omnibench.runner.eta.RunEstimate`) adds up the frame work
of every phase: a terminal shows it as a ``whole run`` bar with the time left; plain output prints
``run: 42% of its frame work done, about 1 h 05 min left`` at most once a minute (:data:`ESTIMATE_EVERY_S`).
"""

from __future__ import annotations

import sys
import time
from typing import Any

from rich.console import Console
from rich.markup import escape
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from omnibench.runner.eta import RunEstimate

#: Seconds between two plain-output lines of the whole run's estimate.
ESTIMATE_EVERY_S = 60.0


class RunProgress:
    """Reports job and frame progress.

    Parameters
    ----------
    quiet : bool
        Print nothing but errors.
    force_plain : bool
        Plain lines even on a terminal.
    """

    def __init__(self, quiet: bool = False, force_plain: bool = False) -> None:
        self.console = Console(stderr=True)
        self.quiet = quiet
        self.rich = not quiet and not force_plain and sys.stderr.isatty()
        self._progress: Progress | None = None
        self._overall: TaskID | None = None
        self._tasks: dict[Any, tuple[TaskID | None, str, int, float]] = {}
        self._total = 0
        self._done = 0
        self._phase: tuple[str, float] | None = None
        self.estimate = RunEstimate()
        self._work: dict[Any, tuple[float, int, float]] = {}  # job -> (its work, its frames, work credited)
        self._run_task: TaskID | None = None
        self._estimate_shown = time.perf_counter()

    def __enter__(self) -> RunProgress:
        if self.rich:
            self._progress = Progress(
                TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                TextColumn("{task.fields[rate]}"), TimeElapsedColumn(), TimeRemainingColumn(),
                console=self.console, transient=False,
            )
            self._progress.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._progress is not None:
            self._progress.stop()

    def stage(self, title: str, total: int, unit: str = "jobs") -> None:
        """Start a stage of ``total`` work units (generation, detection, evaluation); ``unit`` names them."""
        self._total, self._done = total, 0
        if self._progress is not None:
            if self._overall is not None:
                self._progress.remove_task(self._overall)
            shown = "" if unit == "jobs" else f" ({unit})"
            self._overall = self._progress.add_task(f"[bold]{title}{shown}", total=max(total, 1), rate="")
        elif not self.quiet and total:
            self.console.print(f"{title}: {total} {unit}", highlight=False)

    def job_started(self, key: Any, title: str, frames: int, work: float = 0.0) -> None:
        """A job began (``frames`` = frames it will process, 0 if unknown; ``work`` = its share of the run's
        frame work, :mod:`omnibench.runner.eta`)."""
        self._work[key] = (work, frames, 0.0)
        task = None
        if self._progress is not None:
            task = self._progress.add_task(f"  {escape(title)}", total=max(frames, 1), rate="")
        self._tasks[key] = (task, title, frames, time.perf_counter())

    def frames(self, key: Any, done: int) -> None:
        """Frame progress of a running job."""
        if key in self._work:
            work, total, credited = self._work[key]
            if work and total:
                share = work * min(done, total) / total
                self.estimate.advance(share - credited)
                self._work[key] = (work, total, max(share, credited))
                self._show_estimate()
        if key not in self._tasks or self._progress is None:
            return
        task, _, _, t0 = self._tasks[key]
        rate = done / max(time.perf_counter() - t0, 1e-6)
        if task is not None:
            self._progress.update(task, completed=done, rate=f"{rate:5.1f} fr/s")

    def job_finished(self, key: Any, ok: bool, note: str = "", seconds: float | None = None) -> None:
        """A job ended (``ok`` False for a failure); ``seconds`` is the job's own run time when known
        (otherwise the time since it was queued)."""
        task, title, frames, t0 = self._tasks.pop(key, (None, str(key), 0, time.perf_counter()))
        work, _, credited = self._work.pop(key, (0.0, 0, 0.0))
        self.estimate.advance(work - credited)
        self._done += 1
        seconds = time.perf_counter() - t0 if seconds is None else seconds
        if self._progress is not None:
            if task is not None:
                self._progress.remove_task(task)
            if self._overall is not None:
                self._progress.update(self._overall, completed=self._done)
            if not ok:
                self._progress.console.print(f"[red]failed[/red] {escape(title)}: {escape(note)}", highlight=False)
        elif not self.quiet or not ok:
            status = "done" if ok else "FAILED"
            rate = f", {frames / seconds:.1f} frames/s" if ok and frames and seconds > 0 else ""
            self.console.print(f"[{self._done}/{self._total}] {status} {title} ({seconds:.1f} s{rate}){' ' + note if note else ''}",
                               highlight=False, markup=False)
        self._show_estimate()

    def _show_estimate(self) -> None:
        """The whole run's estimate: the terminal's ``whole run`` bar, or a plain line at most once a minute."""
        line = self.estimate.line()
        if line is None or self.quiet:
            return
        if self._progress is not None:
            left = line.split(", ", 1)[-1]
            if self._run_task is None:
                self._run_task = self._progress.add_task("[bold]whole run (frame work)", total=1000, rate=left)
            self._progress.update(self._run_task, completed=round(1000 * self.estimate.fraction()), rate=left)
            return
        now = time.perf_counter()
        if now - self._estimate_shown >= ESTIMATE_EVERY_S:
            self._estimate_shown = now
            self.console.print(line, highlight=False, markup=False)

    def step(self, phase: str, what: str) -> None:
        """One step of a phase without frames to count (combining, reporting): ``<phase> [<s> s]: <what>``, the
        seconds since the phase's first step (suppressed with ``--quiet``)."""
        now = time.perf_counter()
        if self._phase is None or self._phase[0] != phase:
            self._phase = (phase, now)
        self.log(f"{phase} [{now - self._phase[1]:.1f} s]: {what}")

    def log(self, message: str) -> None:
        """A plain message on one line (suppressed with ``--quiet``)."""
        if not self.quiet:
            (self._progress.console if self._progress is not None else self.console).print(
                message, highlight=False, markup=False, soft_wrap=True)

    def warn(self, message: str) -> None:
        """Print ``warning: <message>`` on one line, even when quiet."""
        (self._progress.console if self._progress is not None else self.console).print(
            f"warning: {message}", highlight=False, markup=False, soft_wrap=True)
