"""Slices of ``configs/paper_full.yaml`` at several sizes: wall time, CPU time, peak memory and disk of a cold run.

``configs/paper_full.yaml`` is [P]'s scale (Sec. V-A: 110 minutes of video per condition, sunny and cloudy). This
script runs the same config with both clips cut to a given number of simulated minutes, each size from an empty cache
of its own, and measures what the run costs:

* wall time and CPU time (the ``omnibench run`` process and every worker it waited for);
* peak memory: the largest sum of the resident set sizes of the run's process tree, sampled every 0.25 s;
* disk: the size of the cache and of the run directory when the run has finished.

It then fits each quantity as ``a + b * minutes`` over the sizes, prints how far each size lies from the line, and
extrapolates to the whole config (2 x 110 = 220 simulated minutes). See ``docs/scale.md`` for the measured table.

Usage (from the repository root, the package installed)::

    python benchmarks/paper_slice.py --minutes 5 10 20 --out /tmp/paper-slice

Every size writes only below ``--out`` (its config, cache and run directory); an existing size folder is refused.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import threading
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import psutil
import yaml

ROOT = Path(__file__).resolve().parents[1]
PAPER_FULL = ROOT / "configs" / "paper_full.yaml"
FULL_MINUTES = 220.0


@dataclass(frozen=True)
class SliceCost:
    """What one cold run of a slice cost."""

    minutes: float
    frames: int
    wall_s: float
    cpu_s: float
    peak_rss_mib: float
    cache_mib: float
    run_dir_mib: float
    exit_code: int


def slice_config(minutes: float) -> dict[str, object]:
    """``configs/paper_full.yaml`` with each of its two clips cut to ``minutes / 2`` simulated minutes."""
    config = yaml.safe_load(PAPER_FULL.read_text())
    config["name"] = f"paper_slice_{minutes:g}min"
    config["description"] = f"configs/paper_full.yaml cut to {minutes:g} simulated minutes (half per condition)"
    for clip in config["clips"]:
        clip["seconds"] = minutes * 60.0 / len(config["clips"])
        scene = str(clip["synthetic"])
        if scene.endswith((".yaml", ".yml")):
            clip["synthetic"] = str((PAPER_FULL.parent / scene).resolve())
    return config


def folder_mib(folder: Path) -> float:
    """Bytes of every file below ``folder``, in MiB (0 when it does not exist)."""
    if not folder.exists():
        return 0.0
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file()) / 2**20


class TreeMemory:
    """Samples the summed RSS of a process and its descendants on a thread; keeps the peak."""

    def __init__(self, pid: int, interval_s: float = 0.25) -> None:
        self.root = psutil.Process(pid)
        self.interval_s = interval_s
        self.peak_bytes = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)

    def __enter__(self) -> TreeMemory:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()

    def _sample(self) -> None:
        while not self._stop.is_set():
            total = 0
            try:
                processes = [self.root, *self.root.children(recursive=True)]
            except psutil.NoSuchProcess:
                return
            for process in processes:
                try:
                    total += process.memory_info().rss
                except psutil.NoSuchProcess:
                    continue
            self.peak_bytes = max(self.peak_bytes, total)
            self._stop.wait(self.interval_s)


def run_slice(minutes: float, out: Path, omnibench: list[str]) -> SliceCost:
    """Run one slice from an empty cache below ``out`` and measure it."""
    folder = out / f"{minutes:g}min"
    if folder.exists():
        raise SystemExit(f"error: {folder}: exists; give another --out or remove it")
    folder.mkdir(parents=True)
    config = folder / "config.yaml"
    config.write_text(yaml.safe_dump(slice_config(minutes), sort_keys=False))
    env = dict(os.environ, OMNIBENCH_CACHE=str(folder / "cache"))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    with open(folder / "run.log", "w") as log:
        process = subprocess.Popen([*omnibench, "run", str(config), "--run-dir", str(folder / "run")],
                                   stdout=log, stderr=subprocess.STDOUT, env=env)
        with TreeMemory(process.pid) as memory:
            code = process.wait()
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    fps = 10.0
    cost = SliceCost(minutes=minutes, frames=int(round(minutes * 60.0 * fps)), wall_s=round(wall, 1),
                     cpu_s=round(cpu, 1), peak_rss_mib=round(memory.peak_bytes / 2**20, 1),
                     cache_mib=round(folder_mib(folder / "cache"), 1),
                     run_dir_mib=round(folder_mib(folder / "run"), 1), exit_code=code)
    (folder / "cost.json").write_text(json.dumps(asdict(cost), indent=2))
    return cost


def linear_fit(xs: list[float], ys: list[float]) -> tuple[float, float]:
    """Least-squares ``(a, b)`` of ``y = a + b x``."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / sxx if sxx else 0.0
    return my - b * mx, b


def report(costs: list[SliceCost]) -> str:
    """The table of the slices, each quantity's linear fit, residuals and the extrapolation to 220 minutes."""
    lines = [f"{'minutes':>8} {'frames':>7} {'wall s':>8} {'CPU s':>8} {'peak RSS MiB':>13} {'cache MiB':>10} "
             f"{'run dir MiB':>12} {'exit':>5}"]
    for c in costs:
        lines.append(f"{c.minutes:>8g} {c.frames:>7} {c.wall_s:>8.1f} {c.cpu_s:>8.1f} {c.peak_rss_mib:>13.1f} "
                     f"{c.cache_mib:>10.1f} {c.run_dir_mib:>12.1f} {c.exit_code:>5}")
    if len(costs) >= 2:
        xs = [c.minutes for c in costs]
        lines.append("")
        lines.append(f"linear fit y = a + b * minutes; largest residual of a size; value at {FULL_MINUTES:g} min "
                     "(configs/paper_full.yaml)")
        for label, key in (("wall s", "wall_s"), ("CPU s", "cpu_s"), ("peak RSS MiB", "peak_rss_mib"),
                           ("cache MiB", "cache_mib"), ("run dir MiB", "run_dir_mib")):
            ys = [float(getattr(c, key)) for c in costs]
            a, b = linear_fit(xs, ys)
            worst = max(abs(y - (a + b * x)) / max(abs(y), 1e-9) for x, y in zip(xs, ys, strict=True))
            lines.append(f"  {label:<13} a = {a:10.1f}  b = {b:9.2f} per min  largest residual {worst:6.1%}  "
                         f"at {FULL_MINUTES:g} min: {a + b * FULL_MINUTES:10.1f}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--minutes", type=float, nargs="+", default=[5.0, 10.0, 20.0],
                        help="simulated minutes of each slice, both conditions together (default: 5 10 20)")
    parser.add_argument("--out", type=Path, required=True, help="folder for the slices' configs, caches and runs")
    parser.add_argument("--keep", action="store_true", help="keep each slice's cache (default: remove it once "
                        "measured, to save disk)")
    args = parser.parse_args(argv)
    omnibench = [sys.executable, "-m", "omnibench"]
    costs = []
    for minutes in args.minutes:
        cost = run_slice(minutes, args.out, omnibench)
        costs.append(cost)
        print(report(costs), flush=True)
        print(flush=True)
        if not args.keep:
            shutil.rmtree(args.out / f"{minutes:g}min" / "cache")
    (args.out / "report.txt").write_text(report(costs) + "\n")
    return 0 if all(c.exit_code == 0 for c in costs) else 1


if __name__ == "__main__":
    raise SystemExit(main())
