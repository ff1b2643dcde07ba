"""What each stage of the main job costs per frame, and where the main job's time goes.

Run with ``make bench-stages`` (or ``make bench``, which runs every benchmark). Two benchmarks:

* **stages**: in this process, on one short clip of the ``sunny`` preset at the main job's frame size
  (1280x640 dual-fisheye, 10 fps), the cost per frame of rendering a frame (``generate_clip``), reading it back
  from the frame store, the shared front end (gamma and dual-fisheye -> ERP at each distinct front-end setting of
  ``configs/sunny.yaml``'s detectors, [P] Sec. III-A), each detector's own stages and each tracker (from the
  timing tables of the runner's one pass over the clip, ``docs/internals.md``, Runner), the pass as a whole, and
  evaluating each detector's tables (the evaluate job). Wall and CPU milliseconds per frame
  (``time.process_time``: another job on a shared machine does not inflate it), each as a ratio to reading a frame,
  the reference measured in the same run. The timing tables are wall times (the runner's clock); the pass's CPU
  time is measured as a whole.
* **phases**: a short slice of ``configs/sunny.yaml`` (its detectors and trackers on one short sunny clip) run by
  ``omnibench.run`` into a cold temporary cache, and the phases its manifest records (``extra.phases``) as
  fractions of the run.

The rows go to the terminal summary (``bench_report``) and to ``extra_info``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import cv2
import pandas as pd

import omnibench
from omnibench import rundir
from omnibench.clips.loader import open_clip
from omnibench.clips.synth.generate import generate_clip
from omnibench.clips.synth.presets import scene_for
from omnibench.config import load_config
from omnibench.detectors.frontend import FRONT_END_STAGES, FrontEnd
from omnibench.evaluation.timing import TOTAL
from omnibench.manifest import Manifest
from omnibench.runner import work
from omnibench.runner.outcome import RunOutcome
from omnibench.runner.plan import build_plan, clip_passes, clip_refs

ROOT = Path(__file__).resolve().parents[1]
MAIN_JOB = ROOT / "configs" / "sunny.yaml"
#: Seconds of the clip the stages are measured on (10 fps: 60 frames), and of the phase-split slice.
SECONDS = 6.0
PHASE_SECONDS = 6.0
#: Frames left out of the per-frame means (first calls, model initialisation), and passes over the frame store.
SKIP = 10
READ_PASSES = 3


@dataclass(frozen=True)
class Cost:
    """Milliseconds per frame of one stage; ``cpu_ms`` None where only wall time is measured."""

    stage: str
    wall_ms: float
    cpu_ms: float | None


@dataclass(frozen=True)
class Timed:
    """Wall and CPU seconds of a call."""

    wall_s: float
    cpu_s: float


def timed(fn: Callable[[], object]) -> Timed:
    """Wall and CPU seconds of one call of ``fn``."""
    wall0, cpu0 = time.perf_counter(), time.process_time()
    fn()
    return Timed(time.perf_counter() - wall0, time.process_time() - cpu0)


def per_frame(stage: str, t: Timed, frames: int) -> Cost:
    return Cost(stage, 1000.0 * t.wall_s / frames, 1000.0 * t.cpu_s / frames)


def _ratio(value: float | None, reference: float | None) -> str:
    return "-" if value is None or not reference else f"{value / reference:.1f}"


def table_lines(costs: list[Cost], reference: Cost) -> list[str]:
    """The stage table: stage, wall and CPU ms/frame, each over reading a frame."""
    width = max(len(c.stage) for c in costs)
    head = f"{'stage':<{width}}  {'wall ms/frame':>13}  {'CPU ms/frame':>12}  {'wall/read':>9}  {'CPU/read':>8}"
    lines = [head, "-" * len(head)]
    for c in costs:
        cpu = "-" if c.cpu_ms is None else f"{c.cpu_ms:.2f}"
        lines.append(f"{c.stage:<{width}}  {c.wall_ms:>13.2f}  {cpu:>12}  {_ratio(c.wall_ms, reference.wall_ms):>9}  "
                     f"{_ratio(c.cpu_ms, reference.cpu_ms):>8}")
    return lines


def _main_job_slice(seconds: float, runs_dir: Path):
    """``configs/sunny.yaml`` with one short sunny clip (its detectors, trackers and evaluation as they are)."""
    return load_config(MAIN_JOB, {"clips": [{"synthetic": "sunny", "seed": 1, "seconds": seconds}],
                                  "output": {"runs_dir": str(runs_dir)}})


def _frames(clip) -> Iterator:
    yield from clip.frames()


def _own_ms(timings: pd.DataFrame) -> float:
    """Mean ms per frame of the stages a job timed for itself (neither shared nor the front end), past :data:`SKIP`."""
    own = timings[(timings["stage"] != TOTAL) & (timings["shared_by"] == 1)
                  & ~timings["stage"].isin(sorted(FRONT_END_STAGES))]
    per = own[own["frame"] >= SKIP].groupby("frame")["ms"].sum()
    return float(per.mean()) if len(per) else 0.0


def _tracker_ms(timings: pd.DataFrame) -> float:
    """Mean ms per frame of a tracker's timing table past :data:`SKIP`."""
    per = timings[timings["frame"] >= SKIP].groupby("frame")["ms"].sum()
    return float(per.mean()) if len(per) else 0.0


def measure_stages(tmp: Path) -> tuple[list[Cost], Cost, dict[str, str]]:
    """Every stage's cost per frame on one clip, in this process (module docstring); the reading cost is the reference."""
    cv2.setNumThreads(1)  # as in a worker (omnibench.runner.executors)
    loaded = _main_job_slice(SECONDS, tmp / "runs")
    ref = clip_refs(loaded)[0]
    scene = scene_for("sunny")
    generate_clip(scene, tmp / "warm", seed=1, seconds=0.5)  # compiles / loads the renderer's kernels first
    costs: list[Cost] = []
    out = tmp / "clip"
    rendered = timed(lambda: generate_clip(scene, out, seed=1, seconds=SECONDS))
    annotation = out / "clip.omnibench.json"
    clip = open_clip(annotation)
    n = clip.info.num_frames
    costs.append(per_frame("render a frame (generate_clip, frame store included)", rendered, n))
    reads = [timed(lambda: sum(1 for _ in _frames(clip))) for _ in range(READ_PASSES)]
    read = per_frame("read a frame from the frame store (best pass)", min(reads, key=lambda t: t.cpu_s), n)
    costs.append(read)
    ref = replace(ref, path=str(annotation))
    plan = build_plan(loaded, [ref], {ref.clip_id: n})
    facts = {"clip": f"{clip.info.frame_size[0]}x{clip.info.frame_size[1]} {clip.info.projection}, "
                     f"{clip.info.fps:g} fps, {n} frames",
             "detectors": ", ".join(j.detector.label for j in plan.detect_jobs)}
    from omnibench import registry

    settings = dict.fromkeys(s for s in (registry.detectors.create(j.detector.name, j.detector.params)
                                          .front_end_settings for j in plan.detect_jobs) if s is not None)
    frames = list(clip.frames())
    for s in settings:
        front = FrontEnd.of(s)
        front.reset(clip.info)
        front.prepare_frame(frames[0], 0)
        t = timed(lambda front=front, frames=frames: [front.prepare_frame(f, i) for i, f in enumerate(frames)])
        costs.append(per_frame(f"front end (gamma {s.gamma:g}, ERP {front.image_size[0]}x{front.image_size[1]}"
                               f"{', gray' if s.grayscale else ''})", t, n))
    frames.clear()
    (unit,) = clip_passes(plan.detect_jobs, 1)
    dirs = {job.job_id: tmp / "jobs" / job.job_id for job in unit.jobs}
    passed = timed(lambda: work.detect_pass(unit, [str(dirs[j.job_id]) for j in unit.jobs]))
    stage_sum = 0.0
    for job in unit.jobs:
        timings = pd.read_parquet(dirs[job.job_id] / rundir.TIMINGS)
        own = _own_ms(timings)
        stage_sum += own
        stages = sorted(set(timings["stage"]) - set(FRONT_END_STAGES) - {TOTAL})
        costs.append(Cost(f"detector {job.detector.label} own stages ({'+'.join(stages)})", own, None))
        for tracker in job.trackers:
            tt = pd.read_parquet(dirs[job.job_id] / rundir.tracker_timings_file(tracker.label))
            ms = _tracker_ms(tt)
            stage_sum += ms
            costs.append(Cost(f"tracker {tracker.label} (on {job.detector.label})", ms, None))
    costs.append(Cost("sum of the rows above from the timing tables", stage_sum, None))
    costs.append(per_frame(f"detect pass ({len(unit.jobs)} detectors and their trackers, one read and front end, "
                           "records)", passed, n))
    settings_json = loaded.config.evaluation.model_dump(mode="json")
    for job in plan.eval_jobs:
        into = tmp / "eval" / job.job_id
        t = timed(lambda job=job, into=into: work.evaluate(job, [str(dirs[d]) for d in job.detect_jobs], str(into),
                                                           settings_json))
        with_trackers = f" + {', '.join(t.label for t in job.trackers)}" if job.trackers else ""
        costs.append(per_frame(f"evaluate {job.detector.label}{with_trackers}", t, n))
    return costs, read, facts


def test_stage_costs_per_frame(benchmark, bench_report, tmp_path):
    costs, read, facts = benchmark.pedantic(lambda: measure_stages(tmp_path), rounds=1, iterations=1)
    assert read.wall_ms > 0 and all(c.wall_ms >= 0 for c in costs)
    bench_report(f"stage costs per frame ({facts['clip']}; configs/sunny.yaml: {facts['detectors']}; "
                 f"one OpenCV thread; ratios to reading a frame, measured in this run):")
    for line in table_lines(costs, read):
        bench_report("  " + line)
    benchmark.extra_info.update(clip=facts["clip"], stages={c.stage: {"wall_ms": c.wall_ms, "cpu_ms": c.cpu_ms}
                                                            for c in costs})


def test_main_job_phase_split(benchmark, bench_report, tmp_path, monkeypatch):
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))  # cold: the clip is generated in the run
    loaded = _main_job_slice(PHASE_SECONDS, tmp_path / "runs")

    def run() -> tuple[float, RunOutcome]:
        t0 = time.perf_counter()
        outcome = omnibench.run(loaded, quiet=True)
        return time.perf_counter() - t0, outcome

    wall, outcome = benchmark.pedantic(run, rounds=1, iterations=1)
    assert outcome.status == "finished"
    phases = Manifest.load(outcome.run_dir).phases
    recorded = sum(p.wall_s for p in phases)
    cpu = sum(p.cpu_s for p in phases)
    assert 0 < recorded <= wall
    bench_report(f"main job phase split (configs/sunny.yaml, one {PHASE_SECONDS:g} s sunny clip, cold cache, "
                 f"{outcome.computed} jobs, {loaded.config.executor.kind} executor): {wall:.1f} s wall, "
                 f"{cpu:.1f} s CPU; {recorded:.1f} s in the phases")
    for p in phases:
        bench_report(f"  {p.name:<11} {p.wall_s:7.2f} s wall {p.wall_s / wall:6.1%}   {p.cpu_s:7.2f} s CPU "
                     f"{p.cpu_s / cpu if cpu else 0:6.1%}")
    benchmark.extra_info.update(wall_s=wall, phases={p.name: {"wall_s": p.wall_s, "cpu_s": p.cpu_s} for p in phases})

