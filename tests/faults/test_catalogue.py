"""The fault catalogue (tests/faults/cases.py): every bad input gives its exit code and one line naming the file or
key, no traceback, within the case deadline, and writes nothing."""

from __future__ import annotations

import pytest

from tests.faults.cases import CASES
from tests.faults.harness import Case, run_case


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_fault(case: Case, tmp_path, monkeypatch, capsys):
    run_case(case, tmp_path, monkeypatch, capsys)


def test_case_ids_are_unique():
    assert len({c.id for c in CASES}) == len(CASES)


def test_catalogue_holds_at_least_sixty_cases():
    assert len(CASES) >= 60
