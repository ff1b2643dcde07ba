"""Check a run against a baseline (``docs/gate.md``): per metric ok, improved, regressed, missing or new.

A metric of the baseline that the run lacks (a method removed, or a value that became
NaN) counts as *missing* and fails the gate like a regression: a gate must not pass
because a result disappeared. Metrics the run has and the baseline lacks are *new* and
pass. A metric the run *withholds* with a reason (its clips do not support it, e.g. a
false-positive rate without exhaustive annotation) is *not testable*: it neither passes
as a value nor fails as missing, and the gate lists it with the reason.

The tolerance of a rate grows with its sampling error where few units lie behind it
(:mod:`omnibench.gate.sampling`; ``docs/gate.md``, Tolerances): a bin of 3 objects does not
fail because one of them was missed in a rerun.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from omnibench import storage
from omnibench.errors import OmnibenchError
from omnibench.gate.baseline import Baseline, GatedValue, gated_values, run_clip_ids
from omnibench.gate.rules import GateRules
from omnibench.gate.sampling import allowed_worsening
from omnibench.reporting.content import TableBlock
from omnibench.reporting.markdown import md_text, table_markdown
from omnibench.rundir import RunDirectory, require_complete

STATUSES = ("regressed", "missing", "improved", "new", "ok", "not_testable")
_COLUMNS = ["method", "metric", "direction", "baseline", "value", "delta", "allowed", "units", "status", "reason"]


@dataclass
class GateResult:
    """The outcome of one check.

    Parameters
    ----------
    run, baseline : str
        The run directory and the baseline file.
    rows : DataFrame
        One row per gated metric: ``method, metric, direction, baseline, value, delta,
        allowed`` (the tolerated worsening), ``units`` (the units behind a rate that scaled its
        tolerance; 0 for other metrics), ``status`` (:data:`STATUSES`) and ``reason``
        (why a metric is not testable; empty otherwise).
    skipped : int
        Metrics left out by the rules.
    notes : list of str
        Differences in provenance that do not stop the check (config, version).
    """

    run: str
    baseline: str
    rows: pd.DataFrame
    skipped: int
    notes: list[str]

    @property
    def passed(self) -> bool:
        """True when nothing regressed and nothing is missing."""
        return not self.rows["status"].isin(("regressed", "missing")).any()

    def count(self, status: str) -> int:
        """Number of metrics with ``status``."""
        return int((self.rows["status"] == status).sum())

    def headline(self) -> str:
        """One line: passed or failed, with the counts."""
        word = "passed" if self.passed else "FAILED"
        counts = ", ".join(f"{self.count(s)} {s}" for s in STATUSES)
        return f"gate {word}: {len(self.rows)} metrics checked ({counts}; {self.skipped} skipped by the rules)"

    def problems(self) -> pd.DataFrame:
        """Regressed and missing rows, worst first within each method."""
        bad = self.rows[self.rows["status"].isin(("regressed", "missing"))]
        return bad.sort_values(["method", "status", "metric"], kind="stable")

    def to_markdown(self) -> str:
        """The result as Markdown: headline, notes, problems, improvements."""
        lines = [f"# Regression gate: {md_text(self.run)}", "", f"Baseline: {md_text(self.baseline)}", "",
                 f"**{self.headline()}**", ""]
        lines += [f"- {md_text(n)}" for n in self.notes] + ([""] if self.notes else [])
        for key, title, part in (("regressed", "Regressed or missing", self.problems()),
                                 ("improved", "Improved", self.rows[self.rows["status"] == "improved"]),
                                 ("not-testable", "Not testable on these clips",
                                  self.rows[self.rows["status"] == "not_testable"])):
            block = TableBlock(f"gate-{key}", f"{title} ({len(part)})", _printable(part))
            lines += [table_markdown(block), ""] if len(part) else [f"**{block.title}**", "", "none", ""]
        return "\n".join(lines)

    def save(self, path: str | Path) -> Path:
        """Write the result as JSON (every row; NaN as null)."""
        rows = [{k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()}
                for r in self.rows.to_dict(orient="records")]
        data = {"run": self.run, "baseline": self.baseline, "passed": self.passed, "headline": self.headline(),
                "skipped": self.skipped, "notes": self.notes, "rows": rows}
        return storage.write_text(path, json.dumps(data, indent=1, allow_nan=False) + "\n")


def check_run(run_dir: str | Path, baseline_path: str | Path, rules: GateRules | None = None) -> GateResult:
    """Gate the finished run ``run_dir`` against the baseline file ``baseline_path``.

    Raises
    ------
    OmnibenchError
        Unreadable run or baseline, or a run on other clips than the baseline's.
    """
    rules = rules or GateRules()
    baseline = Baseline.load(baseline_path)
    run = RunDirectory(require_complete(Path(run_dir)))
    clips = run_clip_ids(run)
    if clips != baseline.clips:
        raise OmnibenchError(str(run.path), f"ran on clips {clips}, the baseline {baseline_path} on {baseline.clips}: "
                                            "not comparable (make a baseline of this config)")
    notes = []
    if run.manifest.config_hash != baseline.config_hash:
        notes.append(f"config differs from the baseline's ({baseline.config_name}, "
                     f"{baseline.config_hash[:8]}): expected when an algorithm or parameter changed")
    if run.manifest.omnibench_version != baseline.omnibench_version:
        notes.append(f"omnibench {run.manifest.omnibench_version} against baseline's {baseline.omnibench_version}")
    known = sorted({v.method for v in baseline.values})
    unknown = [m for m in rules.methods or [] if m not in known]
    if unknown:
        raise OmnibenchError("rules: methods", f"{', '.join(map(repr, unknown))} not in the baseline "
                                               f"(it has {', '.join(known)})")
    now = {(v.method, v.metric): v for v in gated_values(run.evaluation)}
    if rules.sampling and not baseline.has_units:
        notes.append(f"baseline {baseline_path} keeps no unit counts (an omnibench-baseline/1 file): rate tolerances "
                     "are scaled by the run's counts; write it again with omnibench baseline RUN --out FILE "
                     "--overwrite")
    rows, skipped, seen, used = [], 0, set(), set()
    for ref in baseline.values:
        key = (ref.method, ref.metric)
        seen.add(key)
        rule = rules.rule_for(*key)
        used.add(id(rule))
        if rule.skip or not rules.gates(ref.method):
            skipped += 1
            continue
        new = now.get(key)
        units = ref.units if baseline.has_units else (new.units if new is not None else 0)
        fixed = rule.abs + rule.rel * abs(ref.value) if math.isfinite(ref.value) else 0.0
        allowed = allowed_worsening(fixed, ref.value, units, scaled=rules.sampling)
        rows.append(_judge(ref, new, allowed, units if rules.sampling else 0, rules.use_ci))
    for key, value in now.items():
        if key not in seen and rules.gates(value.method) and not rules.rule_for(*key).skip:
            status = "not_testable" if value.withheld else "new"
            rows.append([value.method, value.metric, value.direction, math.nan, value.value, math.nan, math.nan,
                         value.units, status, value.withheld])
    if not rows:
        raise OmnibenchError(str(baseline_path), "the rules leave no metric to gate")
    notes += [f"rule {k} (match {r.match!r}, method {r.method!r}) applies to no metric of the baseline"
              for k, r in enumerate(rules.rules) if id(r) not in used]
    table = pd.DataFrame(rows, columns=_COLUMNS)
    return GateResult(str(run.path), str(baseline_path), table, skipped, notes)


def _judge(ref: GatedValue, new: GatedValue | None, allowed: float, units: int, use_ci: bool) -> list[Any]:
    """One row of the gate table (``status``, then ``reason``)."""
    value = new.value if new is not None else math.nan
    row = [ref.method, ref.metric, ref.direction, ref.value, value, value - ref.value, allowed, units]
    if new is not None and new.withheld:
        return [*row[:6], math.nan, units, "not_testable", new.withheld]  # nothing is allowed or judged
    if ref.withheld:
        return row + ["new" if new is not None else "missing", ""]
    if not math.isfinite(ref.value):
        return row + ["ok" if new is not None else "missing", ""]
    if not math.isfinite(value):
        return row + ["missing", ""]
    worse = ref.value - value if ref.direction == "higher" else value - ref.value
    if worse > allowed and not (use_ci and _inside(value, ref)):
        return row + ["regressed", ""]
    return row + ["improved" if worse < -allowed else "ok", ""]


def _inside(value: float, ref: GatedValue) -> bool:
    """True when ``value`` lies in the baseline's interval (False without one)."""
    return math.isfinite(ref.ci_lo) and math.isfinite(ref.ci_hi) and ref.ci_lo <= value <= ref.ci_hi


def _printable(part: pd.DataFrame) -> pd.DataFrame:
    out = part[["method", "metric", "baseline", "value", "delta", "allowed", "units", "status", "reason"]].copy()
    for col in ("baseline", "value", "delta", "allowed"):
        out[col] = [f"{v:.4g}" if math.isfinite(v) else "" for v in out[col]]
    return out
