"""A stored baseline: the gated metrics of one finished run, with their direction (``docs/gate.md``).

Values are those of the run's ``metrics.json`` as the comparison reads them
(:func:`omnibench.evaluation.results.metric_table`): detection rates per class and
distance bin with their bootstrap intervals, false positives, localisation, pixel and
tracking metrics. Timing is not kept: it depends on the machine. The clips the run
used are kept too, so that a run on other clips is refused instead of compared.

Format ``omnibench-baseline/2`` keeps with every rate the number of independent units behind
it (objects, or blocks of frames), from which the gate scales the rate's tolerance
(``docs/gate.md``, Tolerances). Files of format ``omnibench-baseline/1`` have no such counts
and are still read (:attr:`Baseline.has_units` is False; the gate then says so and takes the
counts from the run it checks).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from omnibench import storage
from omnibench.errors import OmnibenchError
from omnibench.evaluation.results import RunEvaluation, metric_table
from omnibench.rundir import RunDirectory

BASELINE_FORMAT = "omnibench-baseline/2"
#: The format before the unit counts; still read.
BASELINE_FORMAT_V1 = "omnibench-baseline/1"


@dataclass(frozen=True, slots=True)
class GatedValue:
    """One metric of one method in a baseline.

    Parameters
    ----------
    method, metric : str
        Method label and metric name (as in ``omnibench compare``).
    value : float
        The value (NaN when the run could not compute it).
    ci_lo, ci_hi : float
        Its confidence interval (NaN when it has none).
    direction : str
        ``higher`` or ``lower`` is better.
    withheld : str
        Why the run does not report the metric on its clips (empty when it does): the gate
        calls it not testable rather than missing.
    units : int
        Independent units behind a rate (objects, or blocks of frames); 0 for other metrics and
        in baselines written before the counts were kept.
    """

    method: str
    metric: str
    value: float
    ci_lo: float
    ci_hi: float
    direction: str
    withheld: str = ""
    units: int = 0


@dataclass(frozen=True)
class Baseline:
    """The gated metrics of one run and what they were measured on.

    Parameters
    ----------
    source_run : str
        The run directory's name.
    config_name, config_hash : str
        The run's config.
    clips : list of str
        Clip ids of the run (a later run must use the same clips).
    created_utc, omnibench_version, git_commit : str
        Provenance.
    values : list of GatedValue
    has_units : bool
        The file keeps the unit count of every rate (format ``omnibench-baseline/2``); False for
        ``omnibench-baseline/1`` files.
    """

    source_run: str
    config_name: str
    config_hash: str
    clips: list[str]
    created_utc: str
    omnibench_version: str
    git_commit: str
    values: list[GatedValue]
    has_units: bool = True

    @classmethod
    def from_run(cls, run_dir: str | Path) -> Baseline:
        """The baseline of a finished run directory."""
        run = RunDirectory(run_dir)
        manifest = run.manifest
        return cls(source_run=run.path.name, config_name=run.name, config_hash=manifest.config_hash,
                   clips=run_clip_ids(run), created_utc=datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
                   omnibench_version=manifest.omnibench_version, git_commit=manifest.git_commit or "",
                   values=gated_values(run.evaluation))

    def save(self, path: str | Path) -> Path:
        """Write the baseline as JSON (atomically; NaN written as null)."""
        data = asdict(self)
        del data["has_units"]
        data["format"] = BASELINE_FORMAT
        data["values"] = [{k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in row.items()}
                          for row in data["values"]]
        return storage.write_text(path, json.dumps(data, indent=1, allow_nan=False) + "\n")

    @classmethod
    def load(cls, path: str | Path) -> Baseline:
        """Read a baseline file.

        Raises
        ------
        OmnibenchError
            Missing or unreadable file, or not a baseline of this format.
        """
        p = Path(path)
        data = storage.read_json(p, "baseline file")
        if not isinstance(data, dict) or data.get("format") not in (BASELINE_FORMAT, BASELINE_FORMAT_V1):
            raise OmnibenchError(str(p), f"not an omnibench baseline (expected \"format\": \"{BASELINE_FORMAT}\"; "
                                         "write one with omnibench baseline RUN --out FILE)")
        has_units = data["format"] == BASELINE_FORMAT
        try:
            values = [_gated_value(row, has_units) for row in data["values"]]
            return cls(source_run=str(data["source_run"]), config_name=str(data["config_name"]),
                       config_hash=str(data["config_hash"]), clips=[str(c) for c in data["clips"]],
                       created_utc=str(data["created_utc"]), omnibench_version=str(data["omnibench_version"]),
                       git_commit=str(data["git_commit"]), values=values, has_units=has_units)
        except (KeyError, TypeError, ValueError) as exc:
            raise OmnibenchError(str(p), f"malformed baseline ({type(exc).__name__}: {exc})") from None


def _gated_value(row: dict[str, Any], has_units: bool) -> GatedValue:
    direction = str(row["direction"])
    if direction not in ("higher", "lower"):
        raise ValueError(f"direction must be higher or lower, got {direction!r}")

    def number(key: str) -> float:
        v = row[key]
        return math.nan if v is None else float(v)

    units = int(row["units"]) if has_units else 0
    if units < 0:
        raise ValueError(f"units must be >= 0, got {units}")
    return GatedValue(str(row["method"]), str(row["metric"]), number("value"), number("ci_lo"), number("ci_hi"),
                      direction, str(row.get("withheld") or ""), units)


def gated_values(ev: RunEvaluation) -> list[GatedValue]:
    """The gated metrics of an evaluation, each with the direction its family declares (MOTP's follows its unit).

    Metrics withheld on the run's clips are kept, NaN, with the reason; every rate keeps the
    number of units behind it.
    """
    table = metric_table(ev)
    if table.empty:
        return []
    return [GatedValue(str(method), str(metric), float(value), float(lo), float(hi), str(direction), str(withheld),
                       int(units))
            for method, metric, value, lo, hi, direction, withheld, units in zip(
                table["method"], table["metric"], table["value"], table["ci_lo"], table["ci_hi"], table["direction"],
                table["withheld"], table["units"], strict=True)]


def run_clip_ids(run: RunDirectory) -> list[str]:
    """The clip ids of a run, sorted."""
    return sorted(c.clip_id for c in run.jobs.clips)
