"""A real sweep run made without the ``sweep:`` section: labelled detector entries of one component, then its points.

The run is the runner's, on the hand-made scene clip of :mod:`tests.reporting.scene_runs` (96 frames,
480x240): the proposed detector at four contour-length thresholds ``T_h`` and Con1 at two frame-difference
thresholds, each entry with a label of its own, as a sweep expands (``docs/sweeps.md``). ``sweep_points.json`` is
written with :func:`omnibench.sweeps.points.save_points` into the run directory before the run starts.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

from omnibench.sweeps.points import SweepPoint, save_points
from tests.reporting.scene_runs import cache_at, settings_block, write_scene_clip

#: (label, method, component, swept parameters) of every point.
POINTS = (
    ("proposed-th7", "proposed", "proposed", {"min_contour_length": 7}),
    ("proposed-th30", "proposed", "proposed", {"min_contour_length": 30}),
    ("proposed-th60", "proposed", "proposed", {"min_contour_length": 60}),
    ("proposed-th120", "proposed", "proposed", {"min_contour_length": 120}),
    ("con1-tf10", "con1", "con1", {"frame_threshold": 10}),
    ("con1-tf60", "con1", "con1", {"frame_threshold": 60}),
)


def sweep_config(folder: Path, clip: Path, *, name: str = "sweep", formats: str = "[]") -> Path:
    """The config of :data:`POINTS` on ``clip`` (Con1 initialises its median over 20 frames of the 96)."""
    entries = []
    for label, _, component, params in POINTS:
        extra = {"init_frames": 20} if component == "con1" else {}
        entries.append(f"  - name: {component}\n    label: {label}\n    params: {dict(params, **extra)}")
    text = textwrap.dedent(f"""\
        name: {name}
        clips:
          - path: {clip}
            id: scene
        detectors:
        """) + "\n".join(entries) + "\n" + settings_block(folder, formats)
    path = folder / f"{name}.yaml"
    path.write_text(text)
    return path


def points() -> list[SweepPoint]:
    """The :class:`SweepPoint` of every entry of :func:`sweep_config`."""
    return [SweepPoint(label, method, component, "detector", dict(params)) for label, method, component, params in POINTS]


def make_sweep_run(folder: Path, *, formats: str = "[]", name: str = "sweep") -> Path:
    """Run the sweep config (one worker) into a run directory holding its ``sweep_points.json``; return it.

    The points are written into the (new) run directory before the run, as the sweep engine does,
    so the runner writes ``sweep.parquet`` and ``sweep.csv`` after ``metrics.json``.
    """
    from omnibench.api import run

    clip = write_scene_clip(folder / "clip")
    run_dir = folder / "runs" / name
    run_dir.mkdir(parents=True)
    save_points(run_dir, points())
    with cache_at(folder / "cache"):
        outcome = run(sweep_config(folder, clip, name=name, formats=formats), run_dir=run_dir, workers=1,
                      executor="local")
    assert outcome.status == "finished", outcome.failures
    return Path(outcome.run_dir)
