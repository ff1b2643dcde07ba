"""Honest answers on a short clip: nothing scored is absent with its reason, never 0 or 1.

The crafted clip: two tracked pedestrians over 9 frames, scored with a 50-frame warm-up (nothing scored) and
without (everything scored). Each note and claim reason is checked against what the clip really is.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from omnibench.cli import main
from omnibench.evaluation.families.false_positives import FalsePositiveSummary, fp_rate_absence
from omnibench.evaluation.hota import NO_MATCH, NOTHING_SCORED, HotaCounts
from omnibench.evaluation.notes import IDENTITY_METRICS
from omnibench.evaluation.results import MethodEvaluation, RunEvaluation
from omnibench.evaluation.settings import EvaluationSettings
from omnibench.paper import decide

N = 9


def files(tmp_path: Path, ids: bool = True, pred_rows: bool = True) -> tuple[Path, Path]:
    gt = tmp_path / "seq" / "gt" / "gt.txt"
    gt.parent.mkdir(parents=True, exist_ok=True)
    gid = (1, 2) if ids else (-1, -1)
    gt.write_text("".join(f"{f},{gid[0]},100,100,20,40,1,1,1\n{f},{gid[1]},300,100,20,40,1,1,1\n"
                          for f in range(1, N + 1)))
    pred = tmp_path / "trk.txt"
    rows = [f"{f},{k + 1},{x + 1},100,20,40,1,-1,-1,-1" for f in range(1, N + 1)
            for k, x in enumerate((100, 300))] if pred_rows else [f"{N},1,700,400,20,40,1,-1,-1,-1"]
    pred.write_text("\n".join(rows) + "\n")
    return gt, pred


def evaluate(tmp_path: Path, *extra: str, ids: bool = True, pred_rows: bool = True) -> tuple[MethodEvaluation, str]:
    gt, pred = files(tmp_path, ids, pred_rows)
    out = tmp_path / "m.json"
    main(["evaluate", "--gt", str(gt), "--pred", str(pred), "--size", "1000x500", "-o", str(out), "--overwrite",
          *extra])
    return next(iter(RunEvaluation.load(out).methods.values())), out.read_text()


def test_a_warm_up_longer_than_the_clip_leaves_hota_absent_with_its_reason(tmp_path, capsys):
    m, text = evaluate(tmp_path, "--warmup", "50")
    out = capsys.readouterr().out
    hota = m.tracking.hota
    assert set(hota) >= {"hota", "deta", "assa", "loca"}
    assert all(v is None or math.isnan(v) for v in hota.values())   # null in metrics.json, NaN once loaded
    assert re.search(r'"hota": \{[^}]*"loca": null', text)
    assert "HOTA n/a (DetA n/a, AssA n/a)" in out and "HOTA 0.0%" not in out
    assert any(f"hota.loca absent: {NOTHING_SCORED}" in n for n in m.notes)
    assert '"loca": 1.0' not in text and '"hota": 0.0' not in text


def test_the_whole_clip_scored_keeps_its_numbers(tmp_path, capsys):
    m, _ = evaluate(tmp_path)
    assert m.tracking.hota["hota"] > 0.9 and 0 < m.tracking.hota["loca"] < 1
    assert not any("absent" in n for n in m.notes)


def test_no_match_leaves_assa_and_loca_absent_but_hota_zero():
    counts = HotaCounts()
    counts.fn[:] = 5
    summary = counts.summary()
    assert summary["hota"] == 0.0 and summary["deta"] == 0.0
    assert summary["assa"] is None and summary["loca"] is None
    from omnibench.evaluation.hota import absence_reason
    assert absence_reason(summary) == NO_MATCH
    assert absence_reason(HotaCounts().summary()) == NOTHING_SCORED


def test_fp_rate_reason_says_what_the_clip_is(tmp_path, capsys):
    m, _ = evaluate(tmp_path, "--warmup", "50")
    assert m.false_positives is not None  # the clip is exhaustive: the section exists
    assert fp_rate_absence(m.false_positives) == "no frame is scored"
    assert "FP/(TP+FP) not computed (no frame is scored" in capsys.readouterr().out
    assert fp_rate_absence(None) == "no exhaustively annotated clip"
    empty = FalsePositiveSummary(tp=0, fp=0, ignored=0, frames=9, minutes=0.005, fp_rate=math.nan,
                                 fp_per_frame=0.0, fp_per_minute=0.0)
    assert fp_rate_absence(empty) == "no detection in the scored frames"


def test_the_claims_name_the_real_reason(tmp_path):
    m, _ = evaluate(tmp_path, "--warmup", "50")
    methods = {label: MethodEvaluation(label, label, None, ["seq"], {"false_positives": m.false_positives})
               for label in ("proposed", "con1", "con2", "con3")}
    claims = {c.id: c for c in decide(RunEvaluation(methods=methods, settings=EvaluationSettings()))}
    reason = claims["table1_fp_order"].reason
    assert "no frame is scored" in reason and "no exhaustively annotated clip" not in reason


def test_the_motion_note_names_the_real_cause(tmp_path):
    scored_nothing, _ = evaluate(tmp_path, "--warmup", "50")
    assert any(n.endswith("motion state: no frame is scored") for n in scored_nothing.notes)
    assert not any("without track ids" in n for n in scored_nothing.notes)
    without_ids, _ = evaluate(tmp_path / "b", ids=False)
    assert any("motion state: the clip has no track ids" in n for n in without_ids.notes)


def test_the_no_identity_note_is_a_whole_sentence(tmp_path):
    m, text = evaluate(tmp_path, ids=False)
    assert IDENTITY_METRICS.endswith("need no identities and are reported")
    assert any(IDENTITY_METRICS in n for n in m.notes)
    for note in m.notes:  # no note ends on a word that needs more after it
        assert not re.search(r"\b(and|are|is|the|of|to|a|an|or)$", note.strip()), note


@pytest.mark.parametrize("warmup", ["0", "50"])
def test_skipped_predictions_note_has_a_real_frame_range(tmp_path, warmup):
    m, _ = evaluate(tmp_path, "--warmup", warmup)
    for note in m.notes:
        for a, b in re.findall(r"frames (\d+)\.\.(\d+)", note):
            assert int(a) <= int(b), note
