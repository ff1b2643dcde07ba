"""The report's opening table: [P]'s claims with their verdicts, robustness and the sample behind them.

The verdicts are decided by :mod:`omnibench.paper` and stored in ``metrics.json``; this module only
lays them out: one row per claim with the measured values and intervals and "holds in k of n
readings", then the grid of verdicts by reading (``docs/robustness.md``). The verdict words are the
four of ``metrics.json`` (``holds``, ``does_not_hold``, ``inconclusive``, ``not_testable``), the same
in the console, Markdown and HTML.
"""

from __future__ import annotations

import pandas as pd

from omnibench.evaluation.claims import VERDICTS, Claim
from omnibench.evaluation.results import RunEvaluation
from omnibench.paper.quantities import run_sample, sample_text
from omnibench.paper.readings import READINGS
from omnibench.reporting.content import Section, TableBlock, VerdictItem

#: Measured values listed per claim before the rest is summarised.
SHOWN_VALUES = 4
#: What each verdict means, in the order of :data:`VERDICTS` (the legend of the report's badges).
VERDICT_MEANINGS = {
    "holds": "the intervals separate in the claimed order, or clear the claimed threshold",
    "does_not_hold": "the intervals separate the other way",
    "inconclusive": "the intervals overlap, or a value has too few units for an interval",
    "not_testable": "the run lacks a method or quantity the claim needs",
}


def claims_frame(claims: list[Claim]) -> pd.DataFrame:
    """One row per claim: the claim, its source in [P], the verdict, robustness, the reason and the measured values."""
    rows = []
    for c in claims:
        deciding = [m for m in c.measured if m.role == "decides"] or list(c.measured)
        shown = [m.text() for m in deciding[:SHOWN_VALUES]]
        if len(c.measured) > len(shown):
            shown.append(f"... {len(c.measured) - len(shown)} more in metrics.json")
        rows.append({"claim": c.claim, "[P] source": c.source, "verdict": c.verdict,
                     "robustness": c.robustness_text() or "-", "why": c.reason,
                     "measured (95 % CI)": "; ".join(shown) or "-", "id": c.id})
    return pd.DataFrame(rows, columns=["claim", "[P] source", "verdict", "robustness", "why", "measured (95 % CI)",
                                       "id"])


def readings_frame(claims: list[Claim]) -> pd.DataFrame:
    """The grid: one row per claim, one column per reading made, each cell the verdict under that reading."""
    made = [r for r in READINGS if any(r.id in c.readings for c in claims)]
    made += [rid for rid in dict.fromkeys(k for c in claims for k in c.readings) if rid not in {r.id for r in made}]
    columns = [r if isinstance(r, str) else r.id for r in made]
    rows = [{"claim": c.id, **{rid: c.readings.get(rid, "-") for rid in columns}} for c in claims]
    return pd.DataFrame(rows, columns=["claim", *columns])


def readings_legend() -> pd.DataFrame:
    """Every declared reading: its id, what it changes, why it is reasonable and whether it needs a run."""
    return pd.DataFrame([{"reading": r.id, "changes": r.title, "kind": r.kind, "why": r.why} for r in READINGS])


def claims_section(ev: RunEvaluation) -> Section:
    """The claims section (empty when the metrics file predates claims)."""
    section = Section("claims", "Claims of [P] tested on this run")
    if not ev.claims:
        section.intro = "This metrics file has no claims (written before they were computed; re-run the evaluation)."
        return section
    counts = {v: sum(c.verdict == v for c in ev.claims) for v in VERDICTS}
    sample = sample_text(run_sample(ev))
    section.intro = (
        ", ".join(f"{counts[v]} {v}" for v in VERDICTS) + ". "
        + (f"The sample: {sample}. " if sample else "")
        + "A verdict compares intervals: holds where they separate in the claimed order (or clear the threshold), "
        "does_not_hold where they separate the other way, inconclusive where they overlap or a value has too few "
        "units for an interval, not_testable where the run lacks the quantity. 'very high' (90 %), 'high' (80 %) "
        "and the 2x tolerance on figures [P] gives without an interval are reconstructions (docs/robustness.md). "
        "'holds in k of n readings' counts the readings under which the claim was re-decided (table below).")
    section.tables.append(TableBlock("claims-table", "Claims and verdicts", claims_frame(ev.claims),
                                     badges=("verdict",)))
    if any(c.readings for c in ev.claims):
        grid = readings_frame(ev.claims)
        section.tables.append(TableBlock("readings-table", "Verdicts by reading", grid,
                                         badges=tuple(str(c) for c in grid.columns if c != "claim")))
        section.tables.append(TableBlock("readings-legend", "The readings", readings_legend()))
    return section


def verdict_items(ev: RunEvaluation) -> list[VerdictItem]:
    """Each claim of the run with its verdict, in [P]'s order (the report's first screen)."""
    return [VerdictItem(c.id, c.claim, c.source, c.verdict) for c in ev.claims]
