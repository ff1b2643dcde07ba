"""Timing the phases of a run: wall and CPU seconds of generate, open clips, detect, evaluate, combine, readings
and report, recorded in the run's manifest (``extra.phases``, :class:`omnibench.manifest.PhaseTime`) and printed
as one line at the end of the run (``docs/internals.md``, Run directory)."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from omnibench.manifest import PhaseTime

__all__ = ["PhaseClock", "phase_line"]


def _no_workers() -> float:
    return 0.0


class PhaseClock:
    """Measures phases one after the other into :attr:`phases`.

    Parameters
    ----------
    phases : list of PhaseTime
        Where each measured phase is appended (a run's ``RunOutcome.phases``).
    worker_cpu : callable, optional
        The CPU seconds the executor's jobs have spent in worker processes so far (cumulative); the difference over
        a phase is added to this process's own CPU time. None for a phase run in this process only.
    """

    def __init__(self, phases: list[PhaseTime], worker_cpu: Callable[[], float] | None = None) -> None:
        self.phases = phases
        self._worker_cpu = worker_cpu or _no_workers

    @contextmanager
    def phase(self, name: str) -> Iterator[None]:
        """Measure the body as phase ``name``; a phase that raises is recorded up to the exception."""
        wall0, cpu0, workers0 = time.perf_counter(), time.process_time(), self._worker_cpu()
        try:
            yield
        finally:
            cpu = time.process_time() - cpu0 + max(0.0, self._worker_cpu() - workers0)
            self.phases.append(PhaseTime(name, time.perf_counter() - wall0, cpu))


def _seconds(value: float) -> str:
    """Seconds for the console: ``0.4 s``, ``8.2 s``, ``43 s``, ``3 min 31 s``."""
    if value < 10:
        return f"{value:.1f} s"
    if value < 60:
        return f"{value:.0f} s"
    minutes, seconds = divmod(round(value), 60)
    return f"{minutes} min {seconds} s"


def phase_line(phases: tuple[PhaseTime, ...] | list[PhaseTime]) -> str | None:
    """The one console line of a run's phase split (wall time), with the CPU seconds of the whole; None without
    phases.

    Example: ``phases: generate 43 s, open clips 0.3 s, detect 125 s, evaluate 8.2 s, combine 3.1 s, report 20 s
    (3 min 19 s wall, 216 s CPU)``.
    """
    if not phases:
        return None
    wall = sum(p.wall_s for p in phases)
    cpu = sum(p.cpu_s for p in phases)
    split = ", ".join(f"{p.name} {_seconds(p.wall_s)}" for p in phases)
    return f"phases: {split} ({_seconds(wall)} wall, {_seconds(cpu)} CPU)"
