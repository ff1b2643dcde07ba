"""docs/metrics.md defines every matching rule a user can choose, the assignment's ties and the point tracks match on.

A rule added to ``MatchingName`` without its row in the "Matching" table of docs/metrics.md fails here.
"""

from __future__ import annotations

import re
import typing
from pathlib import Path

from omnibench.evaluation.choices import DEFAULT_MATCHING, MatchingName

DOC = Path(__file__).resolve().parents[2] / "docs" / "metrics.md"


def _matching_section() -> str:
    text = DOC.read_text(encoding="utf-8")
    start = text.index("\n## Matching\n")
    end = text.index("\n## ", start + 1)
    return text[start:end]


def test_every_matching_rule_has_a_row_in_the_matching_table():
    section = _matching_section()
    rows = {m.group(1) for m in re.finditer(r"^\| `([a-z_]+)`", section, flags=re.M)}
    assert set(typing.get_args(MatchingName)) <= rows
    assert re.search(rf"^\| `{DEFAULT_MATCHING}` \(default\)", section, flags=re.M)


def test_the_assignment_ties_and_the_track_point_are_defined():
    section = _matching_section()
    assert "**Ties**" in section and "maximises the number of matches" in section
    assert "p_est" in section
