"""``omnibench evaluate --metrics``: only the named metric families are computed, each with the numbers it has in a
full evaluation, and the interval library is then not loaded for a tracking-only evaluation."""

from __future__ import annotations

import json

import pytest

from omnibench.cli.evaluate import FAMILY_NAMES
from omnibench.evaluation.family import section_names
from tests.cli.test_evaluate_startup import _sequence
from tests.cli.test_startup import PROBE, _python
from tests.faults.harness import run_cli

HEAD = ("label", "detector", "tracker", "clips", "notes")


def _evaluate(tmp_path, capsys, name, *extra):
    seq, pred = _sequence(tmp_path / name)
    out = tmp_path / f"{name}.json"
    code, _, err = run_cli(["evaluate", "--gt", str(seq), "--pred", str(pred), "--matching", "iou", "-o", str(out),
                            *extra], capsys)
    return code, err, out


def test_the_help_names_every_family_in_its_declared_order():
    assert list(FAMILY_NAMES) == section_names()


@pytest.mark.parametrize("asked", [["tracking"], ["localisation", "detection_rate"]])
def test_only_the_named_families_are_computed_with_their_full_numbers(tmp_path, capsys, asked):
    full, _, full_out = _evaluate(tmp_path, capsys, "full")
    part, err, part_out = _evaluate(tmp_path, capsys, "part", "--metrics", ",".join(asked))
    assert full == 0 and part == 0, err
    every = json.loads(full_out.read_text())["methods"]["pred+tracks"]
    some = json.loads(part_out.read_text())["methods"]["pred+tracks"]
    assert sorted(k for k in some if k not in HEAD) == sorted(asked)
    for section in asked:
        assert some[section] == every[section]
    assert any("only the metric families" in n for n in some["notes"])


def test_an_unknown_family_is_one_line_naming_the_known_ones(tmp_path, capsys):
    code, err, out = _evaluate(tmp_path, capsys, "bad", "--metrics", "tracking,hotta")
    assert code != 0 and len(err.strip().splitlines()) == 1, err
    assert err.startswith("error: --metrics: no metric family 'hotta' (known: ") and "tracking" in err
    assert not out.exists()


def test_tracking_alone_loads_no_interval_library(tmp_path):
    seq, pred = _sequence(tmp_path)
    argv = ["evaluate", "--gt", str(seq), "--pred", str(pred), "--matching", "iou", "--metrics", "tracking"]
    done = _python("-c", PROBE.format(heavy=("scipy.special",), argvs=[argv]))
    assert done.returncode == 0, done.stderr
    loaded = json.loads(done.stdout.strip().splitlines()[-1])
    assert loaded == {key: [] for key in loaded}, f"imported by evaluate --metrics tracking: {loaded}"
