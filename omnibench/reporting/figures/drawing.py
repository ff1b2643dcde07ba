"""Drawing a report's figures in other processes while the report assembles the rest (``docs/report.md``).

Inside :func:`drawing_processes`, :func:`omnibench.reporting.figures.common.render` pickles each
figure and hands it to one of a few worker processes (``spawn``, as the run's local executor), which
draws its PNG and SVG; the figure's :class:`~omnibench.reporting.figures.common.RenderedFigure` holds
the future of the two files, which the report waits for when it writes them. A pickled figure draws
the same bytes as the figure itself (``tests/reporting/test_figure_drawing.py``). Outside it, or with
one process, figures are drawn where they are made.
"""

from __future__ import annotations

import io
import multiprocessing as mp
import pickle
from collections.abc import Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from contextlib import contextmanager
from contextvars import ContextVar

import matplotlib
from matplotlib.backends.backend_agg import RendererAgg
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox

matplotlib.rcParams["svg.hashsalt"] = "omnibench"  # same figure, same SVG bytes (in every process that draws)

#: Dots per inch of the PNG files.
PNG_DPI = 110

_POOL: ContextVar[ProcessPoolExecutor | None] = ContextVar("omnibench_figure_pool", default=None)


@contextmanager
def drawing_processes(processes: int) -> Iterator[None]:
    """Have the figures rendered in this block drawn by ``processes`` worker processes (none below 2).

    The processes start at once (each imports matplotlib while the caller reads its inputs) and are
    stopped when the block ends, unfinished figures cancelled if it ends by an exception.
    """
    if processes < 2 or _POOL.get() is not None:
        yield
        return
    pool = ProcessPoolExecutor(max_workers=processes, mp_context=mp.get_context("spawn"))
    token = _POOL.set(pool)
    done = False
    try:
        for _ in range(processes):  # start every process now: a worker is spawned per job waiting
            pool.submit(_ready)
        yield
        done = True
    finally:
        _POOL.reset(token)
        pool.shutdown(wait=done, cancel_futures=not done)


def submit(fig: Figure) -> Future[tuple[bytes, bytes]] | None:
    """The future ``(png, svg)`` of ``fig`` drawn by a worker process, or None outside :func:`drawing_processes`."""
    pool = _POOL.get()
    if pool is None:
        return None
    return pool.submit(_draw, pickle.dumps(fig, protocol=pickle.HIGHEST_PROTOCOL))


def _ready() -> None:
    """Nothing: starts a worker process (importing this module imports matplotlib and sets the figure settings)."""


def _draw(blob: bytes) -> tuple[bytes, bytes]:
    return draw(pickle.loads(blob))


def draw(fig: Figure) -> tuple[bytes, bytes]:
    """The PNG and SVG bytes of ``fig`` (:func:`omnibench.reporting.figures.common.render`)."""
    png, svg = io.BytesIO(), io.BytesIO()
    fig.savefig(png, format="png", dpi=PNG_DPI, bbox_inches=tight_png_box(fig), metadata={"Software": None})
    fig.savefig(svg, format="svg", bbox_inches="tight", metadata={"Date": None, "Creator": None})
    return png.getvalue(), svg.getvalue()


def tight_png_box(fig: Figure) -> Bbox:
    """The box (inches) that ``savefig(format="png", dpi=PNG_DPI, bbox_inches="tight")`` crops ``fig`` to.

    ``bbox_inches="tight"`` lays the figure out twice before drawing it (a draw with rendering
    switched off, then the tight box); one layout pass with an Agg renderer at the PNG's resolution
    gives the same box, padded by ``savefig.pad_inches``, so the PNG is drawn after a single pass.
    """
    dpi = fig.dpi
    try:
        fig.dpi = PNG_DPI
        width, height = fig.bbox.size
        box = fig.get_tightbbox(RendererAgg(int(width), int(height), PNG_DPI))
    finally:
        fig.dpi = dpi
    pad = matplotlib.rcParams["savefig.pad_inches"]
    return box.padded(pad, pad)
