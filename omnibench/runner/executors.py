"""Executors: where jobs run. ``serial`` (in this process), ``local`` (process pool), ``dask``.

All three take the same plain functions of :mod:`omnibench.runner.work` and return
results as jobs finish; :class:`Executor` is what the runner calls on them. Results never
depend on the executor or the number of workers: each job is deterministic and
self-contained, and the runner combines results in job order, not completion order.
Worker processes run OpenCV single-threaded so that two workers on two cores do not fight
over threads, and ignore SIGINT: on Ctrl-C only the run itself reports the interrupt (one
``error: interrupted`` line, no worker traceback) and stops its workers (``docs/guarantees.md``,
section 8).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import re
import signal
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass
from multiprocessing.managers import SyncManager
from typing import Any, Protocol, TypeAlias

from omnibench.clips.limits import MAX_WORKERS
from omnibench.errors import OmnibenchError

#: Seconds between a worker's checks that the process that started it is still alive.
PARENT_POLL_SECONDS = 0.5
#: A plain function a job runs (a function of :mod:`omnibench.runner.work`: picklable, self-contained).
Job: TypeAlias = Callable[..., Any]
#: ``(key, result, error)`` of a finished job: its result and None, or None and the exception it raised.
JobResult: TypeAlias = tuple[str, Any, BaseException | None]


@dataclass(frozen=True)
class Timed:
    """A job's value with the CPU seconds its worker process spent on it (what :func:`timed_call` returns)."""

    value: Any
    cpu_s: float


def timed_call(fn: Job, *args: Any) -> Timed:
    """Run ``fn(*args)`` in a worker and measure its CPU seconds there (the run's phase times add them up)."""
    cpu0 = time.process_time()
    value = fn(*args)
    return Timed(value, time.process_time() - cpu0)


def _untimed(value: Any, executor: LocalExecutor | DaskExecutor) -> Any:
    """The job's own value of a :class:`Timed` result, its CPU seconds added to ``executor.worker_cpu_seconds``."""
    if isinstance(value, Timed):
        executor.worker_cpu_seconds += value.cpu_s
        return value.value
    return value


class ProgressQueue(Protocol):
    """Where jobs report frame progress: a job puts ``(key, frames done)``, the runner takes them without waiting."""

    def put(self, item: tuple[str, int], /) -> None:
        """Report ``(key, frames done)``."""

    def get_nowait(self) -> tuple[str, int]:
        """The next report (an exception when there is none)."""


class Executor(Protocol):
    """What the runner calls on an executor (:class:`SerialExecutor`, :class:`LocalExecutor`, :class:`DaskExecutor`).

    A job is submitted under a key and its result comes back under that key, in completion order;
    :func:`make_executor` picks the executor of a config's ``executor`` section.
    """

    @property
    def name(self) -> str:
        """``serial``, ``local`` or ``dask`` (recorded in the run's manifest)."""

    @property
    def workers(self) -> int:
        """How many jobs run at once."""

    @property
    def worker_cpu_seconds(self) -> float:
        """CPU seconds the jobs that returned have spent in worker processes so far (0 for jobs run in this
        process, whose CPU time is this process's own)."""

    def progress_queue(self) -> ProgressQueue | None:
        """A queue the jobs can report frame progress into, or None when progress is not streamed back."""

    def submit(self, key: str, fn: Job, *args: Any) -> None:
        """Run ``fn(*args)`` under ``key``."""

    def results(self, poll: Callable[[], None] | None = None) -> Iterator[JobResult]:
        """Yield the :data:`JobResult` of every submitted job as it finishes (``poll`` runs between checks)."""

    def close(self, cancel: bool = False) -> None:
        """Release the executor (dropping the jobs not started when ``cancel``)."""

    def local_pool(self) -> ProcessPoolExecutor | None:
        """The worker processes of this machine, for work outside the job model while the executor is open (the
        report's figures, ``docs/report.md``); None when its workers are elsewhere or there are none."""


class WorkerDied(RuntimeError):
    """The worker process running a job ended without a result (killed by a signal, out of memory)."""


def _init_worker(parent: int | None = None) -> None:
    import cv2

    cv2.setNumThreads(1)
    ignore_interrupts()
    if parent is not None:
        exit_with_parent(parent)


def ignore_interrupts() -> None:
    """Ignore SIGINT in this process (a worker: the run reports Ctrl-C), then unblock it (:func:`interrupts_held`).

    Only the main thread may set a signal handler; elsewhere (a dask worker's thread) nothing changes.
    """
    if threading.current_thread() is not threading.main_thread():
        return
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


@contextmanager
def interrupts_held() -> Iterator[None]:
    """Hold SIGINT back in this thread while worker processes start.

    A new process inherits the signal mask, so a Ctrl-C that comes while it is still importing stays
    pending until its initializer ignores it (:func:`ignore_interrupts`); here it is delivered as soon
    as the block ends.
    """
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def exit_with_parent(parent: int) -> None:
    """Make this process exit as soon as ``parent`` is gone (a killed run leaves no worker behind)."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_SECONDS)
        os._exit(1)

    threading.Thread(target=watch, name="omnibench-parent-watch", daemon=True).start()


def _init_manager(parent: int) -> None:
    exit_with_parent(parent)


class SerialExecutor:
    """Runs each job in this process when it is collected (``--workers 1``)."""

    name = "serial"
    workers = 1
    worker_cpu_seconds = 0.0

    def __init__(self) -> None:
        self._pending: list[tuple[str, Job, tuple[Any, ...]]] = []

    def progress_queue(self) -> ProgressQueue:
        """A queue jobs can report frame progress into."""
        import queue

        return queue.SimpleQueue[tuple[str, int]]()

    def submit(self, key: str, fn: Job, *args: Any) -> None:
        """Queue ``fn(*args)`` under ``key``."""
        self._pending.append((key, fn, args))

    def results(self, poll: Callable[[], None] | None = None) -> Iterator[JobResult]:
        """Yield ``(key, result, error)`` for every submitted job."""
        while self._pending:
            key, fn, args = self._pending.pop(0)
            try:
                value = fn(*args)
            except Exception as exc:
                yield key, None, exc
            else:
                yield key, value, None
            if poll:
                poll()

    def close(self, cancel: bool = False) -> None:
        """Drop queued jobs."""
        self._pending.clear()

    def local_pool(self) -> None:
        """None: jobs run in this process."""
        return None


class LocalExecutor:
    """A pool of worker processes on this machine (``spawn`` start method).

    Workers exit when this process dies. When a worker dies mid-job the pool breaks and every
    job it held fails with it; those jobs are then rerun one at a time, each in a fresh
    one-worker pool, so only the job whose worker dies again is reported (:class:`WorkerDied`).
    """

    name = "local"

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.worker_cpu_seconds = 0.0
        self._ctx = mp.get_context("spawn")
        self._pool = self._new_pool(workers)
        self._manager = SyncManager(ctx=self._ctx)
        with interrupts_held():
            self._manager.start(_init_manager, (os.getpid(),))
        self._futures: dict[Future[Any], str] = {}
        self._calls: dict[str, tuple[Job, tuple[Any, ...]]] = {}

    def _new_pool(self, workers: int) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=workers, mp_context=self._ctx, initializer=_init_worker,
                                   initargs=(os.getpid(),))

    def progress_queue(self) -> ProgressQueue:
        """A queue shared with the workers for frame progress."""
        queue: ProgressQueue = self._manager.Queue()
        return queue

    def submit(self, key: str, fn: Job, *args: Any) -> None:
        """Start ``fn(*args)`` in a worker."""
        self._calls[key] = (fn, args)
        with interrupts_held():  # the pool starts a worker process on a submit, while it has fewer than its number
            future = self._pool.submit(timed_call, fn, *args)
        self._futures[future] = key

    def results(self, poll: Callable[[], None] | None = None) -> Iterator[JobResult]:
        """Yield ``(key, result, error)`` as jobs finish (``poll`` runs between checks)."""
        while self._futures:
            done, _ = wait(list(self._futures), timeout=0.2, return_when=FIRST_COMPLETED)
            if poll:
                poll()
            broken: list[str] = []
            for fut in done:
                key = self._futures.pop(fut)
                exc = fut.exception()
                if isinstance(exc, BrokenProcessPool):
                    broken.append(key)
                    continue
                self._calls.pop(key, None)
                yield key, (None if exc else _untimed(fut.result(), self)), exc
            if broken:
                yield from self._recover(broken)

    def _recover(self, broken: list[str]) -> Iterator[JobResult]:
        """Rerun the jobs of a broken pool one by one, then carry on in a fresh pool."""
        held = broken + list(self._futures.values())
        self._futures.clear()
        self._pool.shutdown(wait=False, cancel_futures=True)
        for key in held:
            fn, args = self._calls.pop(key)
            alone = self._new_pool(1)
            try:
                with interrupts_held():
                    future = alone.submit(timed_call, fn, *args)
                value = _untimed(future.result(), self)
            except BrokenProcessPool:
                yield key, None, WorkerDied("the worker process running this job died (killed by a signal or out "
                                            "of memory)")
            except Exception as exc:
                yield key, None, exc
            else:
                yield key, value, None
            finally:
                alone.shutdown(wait=True)
        self._pool = self._new_pool(self.workers)

    def close(self, cancel: bool = False) -> None:
        """Shut the pool down; with ``cancel`` (Ctrl-C, a failed run) drop the queued jobs and stop the running ones.

        The workers ignore SIGINT, so a cancelled pool ends them itself rather than wait for their jobs.
        """
        if cancel:
            terminate = getattr(self._pool, "terminate_workers", None)  # Python 3.14
            if terminate is not None:
                terminate()
            else:
                processes = getattr(self._pool, "_processes", None) or {}
                for process in list(processes.values()):
                    process.terminate()
        self._pool.shutdown(wait=True, cancel_futures=cancel)
        self._manager.shutdown()

    def local_pool(self) -> ProcessPoolExecutor:
        """The worker processes (already started, omnibench imported): the report draws its figures on them."""
        return self._pool


class DaskExecutor:
    """Jobs on a dask ``distributed`` cluster: a running scheduler, or a LocalCluster started here."""

    name = "dask"

    def __init__(self, workers: int, address: str | None) -> None:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise OmnibenchError("executor.kind", "dask is not installed: pip install 'omnibench[dask]'") from None
        self._cluster = None
        if address:
            try:
                self._client = Client(address, timeout="10s")
            except OSError as exc:
                raise OmnibenchError("executor.address", f"cannot reach the dask scheduler at {address}: {exc}") from None
        else:
            self._cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                         dashboard_address=None, silence_logs=40)
            self._client = Client(self._cluster)
        self._client.run(_init_worker)
        self.workers = len(self._client.scheduler_info().get("workers", {})) or workers
        self.worker_cpu_seconds = 0.0
        self._futures: dict[Any, str] = {}  # distributed.Future -> key

    def progress_queue(self) -> None:
        """Frame progress is not streamed back from dask workers (job-level progress only)."""
        return None

    def submit(self, key: str, fn: Job, *args: Any) -> None:
        """Submit ``fn(*args)`` to the cluster."""
        fut = self._client.submit(timed_call, fn, *args, pure=False)
        self._futures[fut] = key

    def results(self, poll: Callable[[], None] | None = None) -> Iterator[JobResult]:
        """Yield ``(key, result, error)`` as jobs finish."""
        from distributed import as_completed

        futures = list(self._futures)
        self._futures = {f: self._futures[f] for f in futures}
        for fut in as_completed(futures):
            key = self._futures.pop(fut)
            if poll:
                poll()
            if fut.status == "error":
                yield key, None, fut.exception()
            else:
                yield key, _untimed(fut.result(), self), None

    def close(self, cancel: bool = False) -> None:
        """Disconnect (and stop the LocalCluster this executor started)."""
        if cancel and self._futures:
            self._client.cancel(list(self._futures))
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def local_pool(self) -> None:
        """None: the workers are the cluster's."""
        return None


def worker_count(workers: int | None) -> int:
    """The number of workers of an executor: ``workers``, or the core count (at most ``MAX_WORKERS``).

    Raises
    ------
    OmnibenchError
        For a count outside ``1 ..`` :data:`~omnibench.clips.limits.MAX_WORKERS`.
    """
    n = workers or min(os.cpu_count() or 1, MAX_WORKERS)
    if not 1 <= n <= MAX_WORKERS:
        raise OmnibenchError("workers", f"must be 1 to {MAX_WORKERS}, got {n}")
    return n


#: Protocols of a dask scheduler address omnibench can reach from its worker processes.
DASK_PROTOCOLS = ("tcp", "tls", "ws", "wss", "ucx")
_ADDRESS = re.compile(r"(?:(?P<protocol>[A-Za-z][A-Za-z0-9+.-]*)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[^\s:/\[\]@]+)"
                      r":(?P<port>[0-9]+)/?")


def check_address(address: str, where: str = "executor.address") -> str:
    """``address`` when it is a dask scheduler address ``[PROTOCOL://]HOST:PORT``, else the one-line error at ``where``.

    Checked before any connection is tried, so a typo is named with its option or key, not as a
    connection failure.
    """
    m = _ADDRESS.fullmatch(address)
    if m is None:
        raise OmnibenchError(where, f"malformed dask scheduler address {address!r} (expected tcp://HOST:PORT, "
                                    "for example tcp://127.0.0.1:8786)")
    protocol = (m.group("protocol") or "tcp").lower()
    if protocol not in DASK_PROTOCOLS:
        raise OmnibenchError(where, f"unknown protocol {protocol!r} in dask scheduler address {address!r} "
                                    f"({', '.join(DASK_PROTOCOLS)})")
    port = int(m.group("port"))
    if not 1 <= port <= 65535:
        raise OmnibenchError(where, f"port {port} of dask scheduler address {address!r} is outside 1..65535")
    return address


def make_executor(kind: str, workers: int | None, address: str | None) -> Executor:
    """The executor for a config's ``executor`` section (``workers`` defaults to the core count; a dask address is
    checked first, :func:`check_address`)."""
    n = worker_count(workers)
    if kind == "dask":
        if address:
            check_address(address)
        return DaskExecutor(n, address)
    if n == 1:
        return SerialExecutor()
    return LocalExecutor(n)
