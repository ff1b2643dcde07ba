"""What a run produced: its failures, job counts and metrics (:class:`RunOutcome`), and one-line error texts."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from omnibench.manifest import PhaseTime
from omnibench.rundir.records import Failure
from omnibench.runner.failures import describe

__all__ = ["Failure", "RunOutcome", "describe"]


@dataclass
class RunOutcome:
    """What a finished run produced."""

    run_dir: Path
    status: str
    failures: list[Failure] = field(default_factory=list)
    reused: int = 0
    computed: int = 0
    metrics: Any = None
    report: Path | None = None
    #: Wall and CPU seconds of each phase so far (``omnibench.runner.phases``; the manifest's ``extra.phases``).
    phases: list[PhaseTime] = field(default_factory=list)

    @property
    def exit_code(self) -> int:
        """0 when every job finished, 1 otherwise."""
        return 0 if self.status == "finished" else 1

