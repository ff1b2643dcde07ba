"""The lighting family's report table: one row per detector and lighting condition that has frames."""

from __future__ import annotations

from omnibench.evaluation.families.lighting import Lighting
from tests.evaluation.test_motion_lighting import _detections, _lit_clip, _run


def test_a_condition_without_frames_has_no_row():
    no_events = _run(_lit_clip(slice(0, 0)), _detections())
    with_events = _run(_lit_clip(slice(10, 15)), _detections(), extra_fp={f: 2 for f in range(10, 15)})
    assert no_events.lighting.event.frames == 0 and with_events.lighting.event.frames == 5
    table = Lighting().table([no_events])
    assert list(table["frames"]) == ["steady"] and list(table["n frames"]) == [20]
    assert "-" not in set(table["FP rate"]) | set(table["detection rate"])  # no empty row left
    both = Lighting().table([with_events])
    assert list(both["frames"]) == ["steady", "event"] and list(both["n frames"]) == [15, 5]
    assert both.loc[1, "FP rate"].startswith(f"{100 * 10 / 15:.1f} %")
