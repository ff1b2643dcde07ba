"""The time left in a whole run: the frame work of its phases, weighted by cost per frame, at the run's own pace.

A long run (``configs/paper_full.yaml``, [P] Sec. V-A's 2 x 110 minutes) spends hours in phases whose jobs
count frames: rendering synthetic clips, the detect passes, the evaluations and the re-scoring readings' evaluations.
A per-stage bar says nothing about the stages still to come, so :class:`RunEstimate` keeps the *work* of the whole
run in one unit: frames times a weight, the cost of one frame of that phase relative to the others
(:data:`WEIGHTS`, measured by ``benchmarks/test_bench_stages.py`` at the main job's frame size). Work still to
come is first estimated from the config (:meth:`RunEstimate.plan`) and replaced by the exact work when its stage
starts (:meth:`RunEstimate.begin`). The pace is the run's own: work done so far over the time spent on it, so the
weights only share the time out between phases and a slower or faster machine changes nothing but the pace.

The estimate ignores phases without frames (combining, the report); ``docs/scale.md`` gives their share at
[P]'s scale. It is a display: nothing it computes is stored or enters a job's identity.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

#: Relative cost of one frame of each kind of work (milliseconds of CPU per frame at 1280x640 on the reference
#: machine of ``docs/scale.md``): rendering a synthetic frame, a detect pass's shared read and front end, each
#: detector (with its trackers) in a pass, and one evaluation job.
WEIGHTS = {"render": 35.0, "pass": 5.0, "detector": 16.0, "evaluate": 5.0}


def pass_work(frames: int, detectors: int) -> float:
    """Work of one detect pass of ``frames`` frames (warm-up included) feeding ``detectors`` detectors."""
    return frames * (WEIGHTS["pass"] + WEIGHTS["detector"] * detectors)


def render_work(frames: int) -> float:
    """Work of rendering ``frames`` synthetic frames."""
    return frames * WEIGHTS["render"]


def evaluate_work(frames: int) -> float:
    """Work of one evaluation job over ``frames`` scored frames."""
    return frames * WEIGHTS["evaluate"]


def format_duration(seconds: float) -> str:
    """``"1 h 05 min"``, ``"12 min"``, ``"40 s"``: a remaining time as a person reads it."""
    seconds = max(0.0, seconds)
    if seconds < 60:
        return f"{seconds:.0f} s"
    minutes = int(round(seconds / 60.0))
    if minutes < 60:
        return f"{minutes} min"
    return f"{minutes // 60} h {minutes % 60:02d} min"


@dataclass
class _Part:
    planned: float = 0.0  # estimated from the config, until the stage starts
    exact: float = 0.0  # the work of the stages that started
    spare: int = 0  # how many more stages of this part are still planned (readings have one per reading)
    each: float = 0.0  # the planned work of each of those stages


class RunEstimate:
    """Work planned and done in a run, and the time left at the pace measured so far.

    Parameters
    ----------
    clock : callable
        Seconds (``time.perf_counter`` by default).
    """

    def __init__(self, clock: Callable[[], float] = time.perf_counter) -> None:
        self._clock = clock
        self._parts: dict[str, _Part] = {}
        self._done = 0.0
        self._started = clock()
        self._detect_frames: dict[str, int] = {}

    def know_detect_jobs(self, jobs: Iterable[tuple[str, int]]) -> None:
        """Record each detect job's scored frames (``(job id, frames)``): an evaluation's work is the frames of the
        detect jobs it reads."""
        self._detect_frames.update(jobs)

    def evaluation_work(self, detect_jobs: Iterable[str]) -> float:
        """Work of one evaluation job reading ``detect_jobs`` (unknown jobs count no frames)."""
        return evaluate_work(sum(self._detect_frames.get(j, 0) for j in detect_jobs))

    def plan(self, part: str, work_each: float, stages: int = 1) -> None:
        """Expect ``stages`` stages of ``part`` (``"detect"``, ``"evaluate"``, ``"readings"`` ...) of about
        ``work_each`` each; replaces an earlier plan of the part's stages that have not started."""
        entry = self._parts.setdefault(part, _Part())
        entry.spare, entry.each = stages, work_each
        entry.planned = stages * work_each

    def begin(self, part: str, work: float) -> None:
        """A stage of ``part`` starts with exactly ``work`` to do (jobs reused from the cache left out)."""
        entry = self._parts.setdefault(part, _Part())
        if entry.spare > 0:
            entry.spare -= 1
            entry.planned = entry.spare * entry.each
        entry.exact += work

    def advance(self, work: float) -> None:
        """``work`` more is done."""
        self._done += max(0.0, work)

    @property
    def total(self) -> float:
        """All work of the run: exact where a stage started, estimated where not."""
        return sum(p.planned + p.exact for p in self._parts.values())

    @property
    def done(self) -> float:
        """Work done so far."""
        return min(self._done, self.total)

    def fraction(self) -> float:
        """Share of the run's work done, 0 to 1."""
        total = self.total
        return self.done / total if total > 0 else 0.0

    def seconds_left(self) -> float | None:
        """Time left at the pace so far, or None before any work is done."""
        elapsed = self._clock() - self._started
        if self.done <= 0 or elapsed <= 0:
            return None
        return (self.total - self.done) * elapsed / self.done

    def line(self) -> str | None:
        """``"run: 42% of its frame work done, about 1 h 05 min left"``, or None before any work is done."""
        left = self.seconds_left()
        if left is None:
            return None
        return f"run: {self.fraction():.0%} of its frame work done, about {format_duration(left)} left"
