"""The paper's reference values: packaged copy equals the repository copy, values as in [P]."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from omnibench.reporting.reference import load_paper_reference, paper_method_key, parse_paper_reference

REPO = Path(__file__).resolve().parents[2]
PAPER_TEXT = REPO.parent / "shared" / "papers" / "P_premachandra2020_360cam_intersection.txt"


def test_packaged_copy_equals_repository_copy():
    packaged = json.loads((REPO / "omnibench" / "reporting" / "paper_reference.json").read_text())
    repo_copy = json.loads((REPO / "reports" / "paper_reference.json").read_text())
    assert packaged == repo_copy


def test_values_are_those_of_the_paper():
    ref = load_paper_reference()
    assert ref.fp_rate_percent == {"con1": 11.3, "con2": 10.3, "con3": 6.2, "proposed": 5.8}
    assert ref.mean_position_difference_px == 1.67
    assert ref.matching_error_rate_percent == 1.8
    assert ref.ms_per_frame == 28.0
    assert ref.image_size == (640, 480)
    assert "3.40 GHz" in ref.machine and "Core i7" in ref.machine
    assert "within 25 m" in ref.detection_rate_qualitative and ref.detection_rate_within_m == 25.0


def test_every_entry_names_its_section():
    raw = load_paper_reference().raw
    for key, entry in raw.items():
        if key != "paper":
            assert entry["section"].startswith("Sec. "), key


def test_quotes_are_in_the_paper_text():
    if not PAPER_TEXT.is_file():
        pytest.skip(f"paper text not found at {PAPER_TEXT}")
    text = " ".join(PAPER_TEXT.read_text(encoding="utf-8").split())
    raw = load_paper_reference().raw
    for key in ("mean_position_difference_px", "matching_error_rate_percent", "processing_time_ms_per_frame",
                "detection_rate"):
        assert raw[key]["quote"] in text, key
    for method, value in (("Con 1", "11.3%"), ("Con 2", "10.3%"), ("Con 3", "6.2%"), ("Proposed", "5.8%")):
        assert f"{method} {value}" in text


@pytest.mark.parametrize(("name", "key"), [("proposed", "proposed"), ("Con1-R", "con1"), ("con_2", "con2"),
                                           ("CON3", "con3"), ("s1_blocks", None), ("mog2", None), ("con4", None)])
def test_paper_method_key(name, key):
    assert paper_method_key(name) == key


def test_fp_rate_for_unknown_method_is_none():
    ref = parse_paper_reference(load_paper_reference().raw)
    assert ref.fp_rate_for("con3r") == 6.2
    assert ref.fp_rate_for("horn_schunck") is None
