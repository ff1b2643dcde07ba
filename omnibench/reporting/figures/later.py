"""A report's figures made by other processes while the report assembles the rest (``docs/report.md``).

Inside :func:`figure_processes`, a figure function decorated with :func:`made_elsewhere` is called in one
of a few worker processes (``spawn``, as the run's local executor; at the end of ``omnibench run``, the run's own
workers) with the same arguments, and returns at
once a :class:`FigureLater`: a :class:`~omnibench.reporting.figures.common.RenderedFigure` whose fields wait
for the worker's result when first read (the report reads them when it writes its files). The worker makes
the same figure, byte for byte (``tests/reporting/test_figure_later.py``). Outside the block, or with one
process, the function runs where it is called. An error in a worker is raised where the figure is read.
:func:`elsewhere` does the same for any module-level call (its result a :class:`~concurrent.futures.Future`):
the failure-case crops (``docs/gallery.md``).
"""

from __future__ import annotations

import functools
import importlib
import multiprocessing as mp
import pkgutil
import signal
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Any, ParamSpec, TypeVar

from omnibench.reporting.figures.common import RenderedFigure

_POOL: ContextVar[Executor | None] = ContextVar("omnibench_figure_processes", default=None)
#: The calls of :func:`afterwards` not yet handed to the workers, inside :func:`figure_processes`.
_HELD: ContextVar[list[_Held] | None] = ContextVar("omnibench_calls_held", default=None)
P = ParamSpec("P")
T = TypeVar("T")


@contextmanager
def figure_processes(processes: int, pool: Executor | None = None) -> Iterator[None]:
    """Have the :func:`made_elsewhere` figures of this block made by ``processes`` worker processes (none below 2).

    The processes start at once (each imports the figure modules while the caller reads its inputs) and are
    stopped when the block ends, unfinished figures cancelled if it ends by an exception. With ``pool`` (the run's
    own worker processes, already started and with omnibench imported) the figures are made there instead and the
    pool is left to its owner; ``processes`` is then how many of its workers are told to import the figure modules.
    """
    if processes < 2 or _POOL.get() is not None:
        yield
        return
    if pool is not None:
        token, held = _POOL.set(pool), _HELD.set([])
        try:
            for _ in range(processes):
                pool.submit(_ready)
            yield
            submit_held()
        finally:
            _HELD.reset(held)
            _POOL.reset(token)
        return
    pool = ProcessPoolExecutor(max_workers=processes, mp_context=mp.get_context("spawn"), initializer=_ignore_interrupts)
    token, held = _POOL.set(pool), _HELD.set([])
    done = False
    try:
        for _ in range(processes):  # start every process now: one is spawned per job waiting
            pool.submit(_ready)
        yield
        submit_held()
        done = True
    finally:
        _HELD.reset(held)
        _POOL.reset(token)
        pool.shutdown(wait=done, cancel_futures=not done)


def made_elsewhere(fn: Callable[P, RenderedFigure]) -> Callable[P, RenderedFigure]:
    """Decorate a module-level figure function: inside :func:`figure_processes` it is called by a worker."""

    @functools.wraps(fn)
    def call(*args: P.args, **kwargs: P.kwargs) -> RenderedFigure:
        pool = _POOL.get()
        if pool is None:
            return fn(*args, **kwargs)
        return FigureLater(pool.submit(_run, fn.__module__, fn.__qualname__, args, kwargs))

    return call


def in_processes() -> bool:
    """Whether :func:`elsewhere` runs its calls in worker processes here (inside :func:`figure_processes`)."""
    return _POOL.get() is not None


def elsewhere(fn: Callable[P, T], *args: P.args, **kwargs: P.kwargs) -> Future[T]:
    """``fn(*args, **kwargs)`` in a worker process inside :func:`figure_processes`, else here and now.

    ``fn`` is a module-level function (a worker imports it by name) and its arguments and result are pickled; the
    returned future holds its result or its exception (outside the block: already finished, the error not raised
    here but where the result is read, as in a worker).
    """
    pool = _POOL.get()
    if pool is not None:
        return pool.submit(_run, fn.__module__, fn.__qualname__, args, kwargs)
    done: Future[T] = Future()
    try:
        done.set_result(fn(*args, **kwargs))
    except Exception as exc:  # noqa: BLE001 - kept for the reader of the result, as a worker's would be
        done.set_exception(exc)
    return done


def afterwards(fn: Callable[P, T], *args: P.args, **kwargs: P.kwargs) -> Future[T]:
    """:func:`elsewhere`, but held back until :func:`submit_held` (or until its result is first waited for).

    The workers take calls in the order they are handed over. The report holds back its many short calls (the
    failure-case crops, clip by clip) until every figure has been handed over, so that the long figures start
    first and the short calls fill the workers after them: the two workers then finish close together
    (``docs/report.md``). Outside :func:`figure_processes` the call runs here and now, as :func:`elsewhere`'s.
    """
    pool, held = _POOL.get(), _HELD.get()
    if pool is None or held is None:
        return elsewhere(fn, *args, **kwargs)
    call = _Held(pool, held, functools.partial(_run, fn.__module__, fn.__qualname__, args, kwargs))
    held.append(call)
    return call


def submit_held() -> None:
    """Hand every call :func:`afterwards` held back to the workers, in the order they were made."""
    held = _HELD.get()
    while held:
        held[0].submit()


class _Held(Future[Any]):
    """A call of :func:`afterwards`: a future that gets the result of the worker's once handed over."""

    def __init__(self, pool: Executor, queue: list[_Held], call: Callable[[], Any]) -> None:
        super().__init__()
        self._pool, self._queue, self._call = pool, queue, call
        self._handed = False

    def submit(self) -> None:
        """Hand this call (and every call held before it) to the workers."""
        while self._queue and not self._handed:
            first = self._queue.pop(0)
            first._handed = True
            first._pool.submit(first._call).add_done_callback(first._copy)

    def _copy(self, made: Future[Any]) -> None:
        if made.cancelled():
            self.cancel()
        elif made.exception() is not None:
            self.set_exception(made.exception())
        else:
            self.set_result(made.result())

    def result(self, timeout: float | None = None) -> Any:
        """The call's result, handing it over first when it is still held."""
        if not self._handed:
            self.submit()
        return super().result(timeout)


class FigureLater(RenderedFigure):
    """A figure a worker process is making: each field waits for it when first read (module docstring)."""

    def __init__(self, made: Future[RenderedFigure], name: str | None = None, title: str | None = None) -> None:
        object.__setattr__(self, "_made", made)
        object.__setattr__(self, "_renamed", (name, title))

    def _figure(self) -> RenderedFigure:
        figure: RenderedFigure = self._made.result()
        name, title = self._renamed
        return figure if name is None or title is None else figure.renamed(name, title)

    @property  # type: ignore[override]
    def name(self) -> str:
        """File stem."""
        return self._renamed[0] or self._figure().name

    @property  # type: ignore[override]
    def title(self) -> str:
        """Heading."""
        return self._renamed[1] or self._figure().title

    @property  # type: ignore[override]
    def caption(self) -> str:
        """Caption."""
        return self._figure().caption

    @property  # type: ignore[override]
    def png(self) -> bytes:
        """PNG image."""
        return self._figure().png

    @property  # type: ignore[override]
    def svg(self) -> bytes:
        """SVG image."""
        return self._figure().svg

    def renamed(self, name: str, title: str) -> RenderedFigure:
        """The same figure under another file stem and title (waits for nothing)."""
        return FigureLater(self._made, name, title)


def _ignore_interrupts() -> None:
    """A worker leaves Ctrl-C to the report's process, which stops it (no traceback of its own)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _ready() -> None:
    """Start a worker process: import the figure modules before the first figure comes."""
    import omnibench.reporting.figures as package

    for info in pkgutil.iter_modules(package.__path__):
        importlib.import_module(f"{package.__name__}.{info.name}")


def _run(module: str, name: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
    """A call of :func:`elsewhere` or of a :func:`made_elsewhere` figure in a worker, the function imported by name
    (no pool there: anything it calls, a decorated figure function too, runs in place)."""
    return getattr(importlib.import_module(module), name)(*args, **kwargs)
