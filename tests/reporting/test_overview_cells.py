"""The report's results table says why a cell has no number: an en dash where it does not apply, ``n/a (reason)``
where nothing was scored (docs/report.md, First screen)."""

from __future__ import annotations

import dataclasses
import math

import pytest

from omnibench.evaluation.results import RunEvaluation
from omnibench.reporting.overview import (
    FP_ONE_TO_ONE,
    FP_PAPER,
    HOTA,
    IDF1,
    MOTA,
    MS,
    NO_OBJECT_SCORED,
    NO_TIMING,
    NO_TRACK_IDS,
    NOT_APPLICABLE,
    overview_table,
)
from omnibench.reporting.style import MethodStyles

DETECTION = "detection, moving within 25 m"
PIPELINE = "proposed+paper_kalman"


@pytest.fixture(scope="module")
def evaluation(scene_run) -> RunEvaluation:
    return RunEvaluation.load(scene_run / "metrics.json")


def _table(ev: RunEvaluation):
    styles = MethodStyles([(m.label, m.detector) for m in ev.methods.values()])
    block = overview_table(ev, styles, 25.0)
    return block, block.frame.set_index("method")


def _with_sections(ev: RunEvaluation, label: str, **sections) -> RunEvaluation:
    m = ev.methods[label]
    changed = dataclasses.replace(m, sections={**m.sections, **sections})
    return dataclasses.replace(ev, methods={**ev.methods, label: changed})


def test_cells_that_do_not_apply_read_an_en_dash_and_the_caption_says_so(evaluation):
    block, table = _table(evaluation)
    assert NOT_APPLICABLE == "\u2013"
    for detector in ("proposed", "mog2"):
        assert list(table.loc[detector, [MOTA, IDF1, HOTA]]) == [NOT_APPLICABLE] * 3
        assert table.loc[detector, DETECTION].split(" ")[1] == "%"  # a rate, not a dash
    assert list(table.loc[PIPELINE, [DETECTION, FP_PAPER, FP_ONE_TO_ONE]]) == [NOT_APPLICABLE] * 3
    assert all(table.loc[PIPELINE, k] not in ("", NOT_APPLICABLE) for k in (MOTA, IDF1, HOTA, MS))
    assert "\u2013 : not applicable" in block.note and "n/a (reason)" in block.note
    assert not (table == "").any().any()  # no cell is left blank


def test_numbers_absent_because_nothing_was_scored_read_na_with_the_reason(evaluation):
    m = evaluation.methods["proposed"]
    nothing = _with_sections(evaluation, "proposed", false_positives=None,
                             timing=dataclasses.replace(m.timing, stages={}))
    t = evaluation.methods[PIPELINE].tracking
    assert t is not None and math.isfinite(t.clear["mota"])
    no_ids = _with_sections(nothing, PIPELINE, tracking=dataclasses.replace(t, clear={}, hota={}))
    _, table = _table(no_ids)
    assert table.loc["proposed", FP_PAPER] == table.loc["proposed", FP_ONE_TO_ONE] == \
        "n/a (no exhaustively annotated clip)"
    assert table.loc["proposed", MS] == f"n/a ({NO_TIMING})"
    assert list(table.loc[PIPELINE, [MOTA, IDF1, HOTA]]) == [f"n/a ({NO_TRACK_IDS})"] * 3
    assert list(table.loc["proposed", [MOTA, IDF1, HOTA]]) == [NOT_APPLICABLE] * 3  # still not applicable
    no_objects = _with_sections(evaluation, "proposed", detection_rate={}, motion_detection_rate=None)
    _, table = _table(no_objects)
    assert table.loc["proposed", DETECTION] == f"n/a ({NO_OBJECT_SCORED})"
    assert table.loc["mog2", DETECTION] == _table(evaluation)[1].loc["mog2", DETECTION]  # the others unchanged
