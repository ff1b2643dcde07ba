"""The report's opening table: [P]'s claims with the verdicts this run's numbers give (issue 15 item 4).

The verdicts are computed by :mod:`omnibench.evaluation.claims` and stored in ``metrics.json``;
this module only lays them out, one row per claim, with the measured values and intervals.
"""

from __future__ import annotations

import pandas as pd

from omnibench.evaluation.claims import Claim
from omnibench.evaluation.results import RunEvaluation
from omnibench.reporting.content import Section, TableBlock

#: How each verdict is shown.
VERDICT_TEXT = {"holds": "holds", "does_not_hold": "does not hold", "not_testable": "not testable"}
#: Measured values listed per claim before the rest is summarised.
SHOWN_VALUES = 4


def claims_frame(claims: list[Claim]) -> pd.DataFrame:
    """One row per claim: id, the claim, its source in [P], the verdict, the reason and the measured values."""
    rows = []
    for c in claims:
        shown = [m.text() for m in c.measured[:SHOWN_VALUES]]
        if len(c.measured) > SHOWN_VALUES:
            shown.append(f"... {len(c.measured) - SHOWN_VALUES} more in metrics.json")
        rows.append({"claim": c.claim, "[P] source": c.source, "verdict": VERDICT_TEXT[c.verdict],
                     "why": c.reason, "measured (95 % CI)": "; ".join(shown) or "-", "id": c.id})
    return pd.DataFrame(rows, columns=["claim", "[P] source", "verdict", "why", "measured (95 % CI)", "id"])


def claims_section(ev: RunEvaluation) -> Section:
    """The claims section (empty when the metrics file predates claims)."""
    section = Section("claims", "Claims of [P] tested on this run")
    if not ev.claims:
        section.intro = "This metrics file has no claims (written before they were computed; re-run the evaluation)."
        return section
    counts = {v: sum(c.verdict == v for c in ev.claims) for v in VERDICT_TEXT}
    section.intro = (f"{counts['holds']} hold, {counts['does_not_hold']} do not hold, {counts['not_testable']} are not "
                     "testable on this run. Verdicts are computed from the intervals: an ordering holds only where the "
                     "intervals separate; 'very high' (90 %), 'high' (80 %) and the tolerance on figures the paper "
                     "gives without an interval (2x) are RECON thresholds (omnibench/evaluation/claims.py).")
    section.tables.append(TableBlock("claims-table", "Claims and verdicts", claims_frame(ev.claims)))
    return section
