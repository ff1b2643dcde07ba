"""The console's claims of [P]: a table when any claim is testable, one line when none is (a sweep run)."""

from __future__ import annotations

import io

from rich.console import Console

from omnibench.evaluation.claims import Claim
from omnibench.runner.summary import print_claims


def _printed(claims: list[Claim]) -> str:
    out = io.StringIO()
    print_claims(claims, Console(file=out, width=160))
    return out.getvalue()


def _claim(cid: str, verdict: str, reason: str) -> Claim:
    return Claim(id=cid, claim="a claim", source="[P]", verdict=verdict, reason=reason)


def test_no_testable_claim_is_one_line_with_the_first_reason() -> None:
    text = _printed([_claim("table1_fp_order", "not_testable", "proposed not in this run"),
                     _claim("fig16_vehicles_30m", "not_testable", "proposed not in this run")])
    assert text.strip().splitlines() == [
        "claims of [P]: none of the 2 is testable in this run (proposed not in this run; details: the report's "
        "first table)"]


def test_a_testable_claim_gives_the_table_with_every_row() -> None:
    text = _printed([_claim("table1_fp_order", "holds", "intervals separate"),
                     _claim("fig16_vehicles_30m", "not_testable", "proposed not in this run")])
    assert "claims of [P] (details" in text and "table1_fp_order" in text and "fig16_vehicles_30m" in text


def test_no_claims_print_nothing() -> None:
    assert _printed([]) == ""
