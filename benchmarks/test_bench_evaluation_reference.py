"""``omnibench evaluate`` against TrackEval and py-motmetrics on large MOTChallenge files.

Seeded synthetic sequences (:mod:`benchmarks.mot_sequences`: moving ground-truth tracks, results = perturbed ground
truth with misses, false positives and identity switches) of 20k and 200k ground-truth rows, and 1M rows when
``OMNIBENCH_BENCH_LARGE=1`` (minutes per tool), are scored by the three tools side by side, each in a fresh
process: ``omnibench evaluate --metrics tracking`` (the command as a user runs it, computing what the two tools
compute: CLEAR-MOT, IDF1 and HOTA), TrackEval and py-motmetrics (:mod:`benchmarks.reference_tools`); the cost of
omnibench's full evaluation (every metric family, the detection rates' intervals included) is printed beside them as
``omnibench (all families)``, outside the verdict. The child's wall time, CPU time and peak resident memory (``wait4``'s
``ru_maxrss``) are measured and printed as a table. Each number is checked against the tool whose rule omnibench
follows (``docs/metrics.md``, Tracking): the CLEAR counts (IDSW, FP, FN, matches) exactly and MOTA and MOTP within
1e-9 against py-motmetrics, HOTA (DetA, AssA) and IDF1 within 1e-9 against TrackEval. TrackEval's CLEAR favours
only the previous frame's matches, so its counts may differ in rare cases (6 switches more than omnibench's at 200k
rows; at 1M rows 32 more switches and 6 more false positives and misses): the difference is printed, not asserted. The numbers are asserted; the costs are not (a shared machine's
load moves them, and a benchmark must not fail on load): a verdict line per size says whether omnibench took less
wall time and less CPU time than both tools and, at 1M rows, less peak memory. With ``OMNIBENCH_BENCH_LARGE=1`` a
2-million-row file is also evaluated by omnibench alone, with a verdict on its targets: at most 40 s and 2 GB peak.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from benchmarks.mot_sequences import write_sequence

REPO = Path(__file__).resolve().parents[1]
LARGE = os.environ.get("OMNIBENCH_BENCH_LARGE") == "1"
SIZES = [20_000, 200_000] + ([1_000_000] if LARGE else [])
TOOLS = ("omnibench", "trackeval", "motmetrics")
TOLERANCE = 1e-9


@dataclass(frozen=True)
class Measured:
    """One tool's run: its numbers and what the run cost."""

    numbers: dict[str, float]
    wall_s: float
    cpu_s: float
    peak_mib: float


def measure(argv: list[str], out: Path) -> Measured:
    """Run ``argv`` in a fresh process; wall, CPU (user + system) and peak RSS of that process."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    start = time.perf_counter()
    proc = subprocess.Popen(argv, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    err = proc.stderr.read().decode() if proc.stderr else ""
    proc.returncode = os.waitstatus_to_exitcode(status)
    assert proc.returncode == 0, f"{argv[:4]} failed: {err[-2000:]}"
    return Measured(json.loads(out.read_text()), wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0)


def run_omnibench(seq, out: Path, *, every_family: bool = False) -> Measured:
    argv = [sys.executable, "-m", "omnibench", "evaluate", "--gt", str(seq.folder), "--pred", str(seq.result),
            "--matching", "iou", "--warmup", "0", "-o", str(out)] + ([] if every_family else ["--metrics", "tracking"])
    m = measure(argv, out)
    tracking = m.numbers["methods"]["pred+tracks"]["tracking"]
    c, h = tracking["clear"], tracking["hota"]
    numbers = {"mota": c["mota"], "motp": c["motp"], "idf1": c["idf1"], "hota": h["hota"], "deta": h["deta"],
               "assa": h["assa"], "idsw": c["idsw"], "fp": c["fp"], "fn": c["fn"], "matches": c["matches"]}
    return Measured(numbers, m.wall_s, m.cpu_s, m.peak_mib)


def run_reference(tool: str, seq, out: Path) -> Measured:
    return measure([sys.executable, "-m", "benchmarks.reference_tools", tool, str(seq.root), seq.name, str(out)], out)


def table(rows: int, results: dict[str, Measured]) -> list[str]:
    return [f"{rows:>9,d} GT rows  {tool:<10s} wall {m.wall_s:7.1f} s  cpu {m.cpu_s:7.1f} s  peak {m.peak_mib:7.0f} MiB"
            for tool, m in results.items()]


@pytest.mark.parametrize("rows", SIZES)
def test_evaluate_is_ahead_of_trackeval_and_motmetrics(rows, tmp_path, bench_report):
    pytest.importorskip("trackeval", reason="trackeval (installed --no-deps) is needed for the reference run")
    pytest.importorskip("motmetrics", reason="py-motmetrics (dev extra) is needed for the reference run")
    seq = write_sequence(tmp_path, rows, seed=rows % 97)
    results = {"omnibench": run_omnibench(seq, tmp_path / "omnibench.json"),
               "trackeval": run_reference("trackeval", seq, tmp_path / "trackeval.json"),
               "motmetrics": run_reference("motmetrics", seq, tmp_path / "motmetrics.json")}
    for line in table(seq.gt_rows, results):
        bench_report(line)
    full = run_omnibench(seq, tmp_path / "omnibench-all.json", every_family=True)
    bench_report(table(seq.gt_rows, {"omnibench": full})[0] + "  (all families, not in the verdict)")
    ours, te, mm = (results[t].numbers for t in TOOLS)
    assert full.numbers == ours  # the tracking numbers do not depend on the other families
    assert ours["idsw"] > 0 and ours["fp"] > 0 and ours["fn"] > 0
    bench_report(f"{seq.gt_rows:>9,d} GT rows  CLEAR counts, TrackEval - omnibench: "
                 + ", ".join(f"{k} {te[k] - ours[k]:+d}" for k in ("idsw", "fp", "fn", "matches")))
    for key in ("idsw", "fp", "fn", "matches"):
        assert ours[key] == mm[key], (key, ours[key], mm[key])
    for key in ("mota", "idf1"):
        assert abs(ours[key] - mm[key]) <= TOLERANCE, (key, ours[key], mm[key])
    for key in ("idf1", "hota", "deta", "assa"):
        assert abs(ours[key] - te[key]) <= TOLERANCE, (key, ours[key], te[key])
    assert abs((1.0 - ours["motp"]) - mm["motp"]) <= TOLERANCE  # motmetrics' MOTP is the mean distance 1 - IoU
    bench_report(verdict(seq.gt_rows, results, memory=rows >= 1_000_000))


def _ahead(results: dict[str, Measured], cost: str) -> bool:
    ours = getattr(results["omnibench"], cost)
    return all(ours < getattr(m, cost) for tool, m in results.items() if tool != "omnibench")


def verdict(rows: int, results: dict[str, Measured], *, memory: bool) -> str:
    """One line: is omnibench ahead of both reference tools in wall and CPU time (and peak memory)?"""
    checks = [("wall", "wall_s"), ("CPU", "cpu_s")] + ([("peak memory", "peak_mib")] if memory else [])
    parts = [f"{name} {'yes' if _ahead(results, cost) else 'NO'}" for name, cost in checks]
    ahead = all(_ahead(results, cost) for _, cost in checks)
    return (f"{rows:>9,d} GT rows  verdict: omnibench {'ahead of' if ahead else 'NOT ahead of'} TrackEval and "
            f"py-motmetrics ({', '.join(parts)}; numbers equal within {TOLERANCE:g})")


@pytest.mark.skipif(not LARGE, reason="set OMNIBENCH_BENCH_LARGE=1 to evaluate the 2-million-row file")
def test_evaluate_two_million_rows(tmp_path, bench_report):
    seq = write_sequence(tmp_path, 2_000_000, seed=2)
    m = run_omnibench(seq, tmp_path / "omnibench.json")
    bench_report(table(seq.gt_rows, {"omnibench": m})[0] + f"  ({seq.result_rows:,d} result rows)")
    met = m.wall_s <= 40.0 and m.peak_mib <= 2048.0
    bench_report(f"{seq.gt_rows:>9,d} GT rows  verdict: omnibench evaluate {'within' if met else 'NOT within'} 40 s "
                 f"wall and 2 GB peak (wall {m.wall_s:.1f} s, CPU {m.cpu_s:.1f} s, peak {m.peak_mib:.0f} MiB)")
    assert m.numbers["idsw"] > 0 and m.numbers["matches"] > 0
