"""``figures.later.afterwards``: calls held back until the figures went to the workers, then handed over in order.

The report holds its failure-case crops back so that the workers start on the long figures first
(``docs/report.md``); a held call still gives its result (or raises its error) wherever it is read.
"""

from __future__ import annotations

import math
from concurrent.futures import Executor, Future
from typing import Any

import pytest

from omnibench.reporting.figures import later


class Recording(Executor):
    """An executor that runs each call at once and records the function names in the order handed over."""

    def __init__(self) -> None:
        self.names: list[str] = []

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> Future[Any]:
        if fn is later._ready:
            self.names.append("ready")
        elif fn is later._run:
            self.names.append(args[1])
        else:  # a held call: the partial of _run
            self.names.append(f"held {fn.args[1]}")
        done: Future[Any] = Future()
        try:
            done.set_result(fn(*args, **kwargs))
        except Exception as exc:  # noqa: BLE001 - kept for the reader, as a worker's
            done.set_exception(exc)
        return done


def test_held_calls_go_after_the_calls_made_meanwhile() -> None:
    pool = Recording()
    with later.figure_processes(2, pool):
        held = later.afterwards(math.hypot, 3.0, 4.0)
        now = later.elsewhere(math.fsum, [1.0, 2.0])
        assert not held.done()
        later.submit_held()
        assert held.result() == 5.0 and now.result() == 3.0
    assert pool.names == ["ready", "ready", "fsum", "held hypot"]


def test_reading_a_held_call_hands_it_and_those_before_it_over() -> None:
    pool = Recording()
    with later.figure_processes(2, pool):
        first = later.afterwards(math.hypot, 3.0, 4.0)
        second = later.afterwards(math.hypot, 6.0, 8.0)
        third = later.afterwards(math.hypot, 5.0, 12.0)
        assert second.result() == 10.0  # no deadlock: handed over when waited for
        assert first.done() and not third.done()
    assert third.result() == 13.0  # the block's end hands the rest over
    assert pool.names == ["ready", "ready", "held hypot", "held hypot", "held hypot"]


def test_a_held_calls_error_is_raised_where_it_is_read() -> None:
    with later.figure_processes(2, Recording()):
        bad = later.afterwards(math.sqrt, -1.0)
        later.submit_held()
    with pytest.raises(ValueError):
        bad.result()


def test_outside_the_workers_a_held_call_runs_at_once() -> None:
    made = later.afterwards(math.hypot, 3.0, 4.0)
    assert made.done() and made.result() == 5.0
    with later.figure_processes(1):  # one process: no workers either
        assert later.afterwards(math.hypot, 6.0, 8.0).done()
