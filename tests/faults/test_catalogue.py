"""The fault catalogue (tests/faults/cases.py): every bad input gives its exit code and one line naming the file or
key, no traceback, within the case deadline, and writes nothing."""

from __future__ import annotations

import pytest

from tests.faults.cases import CASES
from tests.faults.harness import Case, check_no_partial_output, check_outcome, run_child, run_cli, snapshot


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_fault(case: Case, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    monkeypatch.chdir(tmp_path)
    case.build(tmp_path, monkeypatch)
    before = snapshot(tmp_path)
    argv = [a.replace("{tmp}", str(tmp_path)) for a in case.argv]
    code, _, err = run_child(argv, tmp_path) if case.subprocess else run_cli(argv, capsys)
    check_outcome(case, code, err)
    check_no_partial_output(case, before, snapshot(tmp_path))


def test_case_ids_are_unique():
    assert len({c.id for c in CASES}) == len(CASES)


def test_catalogue_holds_at_least_sixty_cases():
    assert len(CASES) >= 60
