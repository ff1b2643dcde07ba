"""Rebuilding a report (``omnibench report RUN_DIR``) of a fixed small run, against a reference figure of the same run.

The run is the test suite's scene run (one 96-frame clip, proposed + paper_kalman and mog2). The reference
is one 2x2-panel matplotlib figure saved as PNG and SVG with ``bbox_inches="tight"``, the way a report figure
was saved before ``figures.common.render`` found the tight box in one pass; measured in the same process,
interleaved with the report, best of several rounds (CPU time: the machine is shared). The ratio says how many
such figures a whole report costs; the report draws six figures, the overlay strip and the failure galleries.
"""

from __future__ import annotations

import io
import shutil
import time

import numpy as np
import pytest
from matplotlib.figure import Figure

from omnibench.reporting.report import build_report
from tests.reporting.scene_runs import make_run

#: Rounds of each measurement (best of).
ROUNDS = 3
#: The most reference figures a report may cost (measured 4.2 once, with a CI check running beside it on 2 cores).
MAX_RATIO = 16.0


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    return make_run(tmp_path_factory.mktemp("bench_report"))


def _reference_figure() -> None:
    fig = Figure(figsize=(10.0, 6.6))
    rng = np.random.default_rng(0)
    for k, ax in enumerate(fig.subplots(2, 2).ravel()):
        x = np.arange(0, 35, 5) + 2.5
        for m in range(4):
            ax.errorbar(x + 0.3 * m, rng.uniform(0, 1, x.size), yerr=0.05, capsize=2, marker="os^D"[m],
                        label=f"method {m}")
        ax.set_title(f"class {k}")
        ax.set_xlabel("distance from camera (m)")
        ax.set_ylabel("detection rate")
        ax.grid(True)
    fig.tight_layout()
    fig.legend(loc="upper left", bbox_to_anchor=(1.0, 0.93))
    for fmt in ("png", "svg"):
        fig.savefig(io.BytesIO(), format=fmt, dpi=110, bbox_inches="tight")


def _cpu(fn) -> float:
    start = time.process_time()
    fn()
    return time.process_time() - start


def test_bench_report_rebuild_against_a_reference_figure(benchmark, small_run, tmp_path, bench_report):
    run = tmp_path / "run"
    shutil.copytree(small_run, run)
    build_report(run)  # imports, font cache and compiled code once, outside the measurement
    _reference_figure()
    report_s, figure_s, wall_s = [], [], []
    for _ in range(ROUNDS):
        figure_s.append(_cpu(_reference_figure))
        start = time.perf_counter()
        report_s.append(_cpu(lambda: build_report(run)))
        wall_s.append(time.perf_counter() - start)
    benchmark.pedantic(lambda: build_report(run), rounds=1, iterations=1)
    ratio = min(report_s) / min(figure_s)
    benchmark.extra_info.update(report_cpu_s=min(report_s), report_wall_s=min(wall_s),
                                reference_figure_cpu_s=min(figure_s), ratio=ratio)
    bench_report(f"report rebuild of the scene run: {min(report_s):.2f} s CPU ({min(wall_s):.2f} s wall), "
                 f"reference figure {min(figure_s):.3f} s CPU, ratio {ratio:.1f} (at most {MAX_RATIO:g})")
    assert ratio <= MAX_RATIO
