"""Failure cases: which cases the gallery chooses (bounded, seeded, distinct objects first), the crops it writes
beside the report, the links that lead there, and the TP / FP / FN colours and non-overlapping labels of overlays."""

from __future__ import annotations

import html
import re

import cv2
import numpy as np
import pandas as pd
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.model import GroundTruthObject
from omnibench.records import DETECTION_COLUMNS
from omnibench.reporting.crops import CROP_PX
from omnibench.reporting.failures import FN, FP, NO_OBJECT, failure_cases
from omnibench.reporting.labels import LabelPlacer
from omnibench.reporting.render import (
    FN_BGR,
    FP_BGR,
    GROUND_TRUTH_BGR,
    TP_BGR,
    UNSCORED_BGR,
    FrameStatus,
    draw_overlay,
)
from omnibench.reporting.report import build_report
from omnibench.rundir import RunDirectory

EDGES = (0.0, 5.0, 10.0, 15.0)


def _gt(frame: int, obj: int, cls: str, distance: float, status: str = "missed") -> dict:
    return {"kind": "gt", "frame": frame, "gt": 0, "object": obj, "cls": cls, "distance_m": distance,
            "bin": "5-10" if 5 <= distance < 10 else "10-15", "x": 10.0 * obj, "y": 20.0, "w": 8.0, "h": 12.0,
            "status": status}


def _det(frame: int, det: int, x: float, status: str = "fp") -> dict:
    return {"kind": "det", "frame": frame, "gt": -1, "object": -1, "det": det, "x": x, "y": 30.0, "w": 6.0,
            "h": 6.0, "status": status}


def _matches() -> pd.DataFrame:
    rows = [_gt(f, 1, "vehicle", 7.0) for f in range(10, 30)]  # one object missed in 20 frames
    rows += [_gt(f, 2, "vehicle", 8.0) for f in range(10, 13)]  # another, in 3
    rows += [_gt(f, 3, "vehicle", 9.0, "matched") for f in range(10, 40)]  # found: never a case
    rows += [_gt(5, 4, "pedestrian", 12.0)]
    rows += [_det(f, 0, 100.0 + f) for f in range(40)] + [_det(f, 1, 20.0, "tp") for f in range(40)]
    rows += [_det(f, 2, 500.0, "duplicate") for f in range(5)]
    return pd.DataFrame(rows)


def _distance(clip_id: str, boxes: np.ndarray) -> np.ndarray:
    return np.where(boxes[:, 0] < 120, 3.0, 11.0)  # FP boxes left of x = 120 stand at 3 m, the others at 11 m


def test_cases_are_bounded_grouped_and_distinct_objects_come_first():
    groups = failure_cases([("c", _matches())], EDGES, seed=0, method="m", distance_of=_distance, per_group=3)
    keys = [(g.kind, g.cls, g.bin) for g in groups]
    assert keys == [(FN, "pedestrian", "10-15"), (FN, "vehicle", "5-10"), (FP, NO_OBJECT, "0-5"),
                    (FP, NO_OBJECT, "10-15")]
    ped, veh, fp_near, fp_far = groups
    assert (ped.total, ped.objects, len(ped.cases)) == (1, 1, 1)
    assert (veh.total, veh.objects, len(veh.cases)) == (23, 2, 3)
    assert {c.object_key for c in veh.cases} == {1, 2}  # both missed objects shown before either twice
    assert all(c.kind == FN and c.cls == "vehicle" and 10 <= c.frame < 30 for c in veh.cases)
    assert (fp_near.total, len(fp_near.cases)) == (20, 3) and (fp_far.total, len(fp_far.cases)) == (20, 3)
    assert all(c.box[0] < 120 and c.distance_m == 3.0 for c in fp_near.cases)
    assert [c.frame for c in veh.cases] == sorted(c.frame for c in veh.cases)


def test_the_choice_is_seeded():
    def frames(seed: int) -> list[list[int]]:
        return [[c.frame for c in g.cases] for g in failure_cases([("c", _matches())], EDGES, seed=seed, method="m",
                                                                    distance_of=_distance, per_group=3)]

    assert frames(0) == frames(0)
    assert any(frames(0) != frames(s) for s in (1, 2, 3))


def test_false_detections_without_a_ground_model_are_of_unknown_distance():
    groups = failure_cases([("c", _matches())], EDGES, seed=0, method="m", per_group=2)
    fp = [g for g in groups if g.kind == FP]
    assert [(g.bin, g.total, len(g.cases)) for g in fp] == [("unknown", 40, 2)]


def test_labels_at_one_place_do_not_overlap():
    image = np.zeros((200, 300, 3), np.uint8)
    placer = LabelPlacer(image)
    rects = [placer.draw(text, (255, 255, 255), (50, 100), (50, 80)) for text in ("cyclist", "vehicle", "wheelchair")]
    assert all(not a.overlaps(b) for i, a in enumerate(rects) for b in rects[i + 1:])
    assert all(0 <= r.x0 and r.x1 <= 300 and 0 <= r.y0 and r.y1 <= 200 for r in rects)


def _near(image: np.ndarray, x: int, y: int, colour: tuple[int, int, int]) -> bool:
    patch = image[y - 1:y + 2, x - 1:x + 2].reshape(-1, 3).astype(int)
    return bool((np.abs(patch - colour).sum(axis=1) < 40).any())


def test_overlay_colours_what_the_evaluation_decided():
    frame = np.full((120, 240, 3), 90, np.uint8)
    dets = pd.DataFrame([{c: 0 for c in DETECTION_COLUMNS} | {"det": 0, "x": 20, "y": 20, "w": 20, "h": 20},
                         {c: 0 for c in DETECTION_COLUMNS} | {"det": 1, "x": 120, "y": 20, "w": 20, "h": 20}],
                        columns=list(DETECTION_COLUMNS)).astype(DETECTION_COLUMNS)
    gt = (GroundTruthObject(1, "vehicle", Box(18, 18, 24, 24)), GroundTruthObject(2, "cyclist", Box(180, 60, 20, 30)))
    status = FrameStatus({0: "tp", 1: "fp"}, {0: "matched", 1: "missed"})
    out = draw_overlay(frame, dets, None, gt, (1.0, 1.0), periodic=False, status=status)
    assert _near(out, 20, 30, TP_BGR) and _near(out, 120, 30, FP_BGR)
    assert _near(out, 18, 35, GROUND_TRUTH_BGR) and _near(out, 180, 75, FN_BGR)
    grey = draw_overlay(frame, dets, None, gt, (1.0, 1.0), periodic=False, status=FrameStatus({}, {}))
    assert _near(grey, 120, 30, UNSCORED_BGR) and not _near(grey, 120, 30, FP_BGR)


@pytest.mark.slow
def test_the_report_links_the_galleries_and_their_crops_are_files(scene_run):
    build_report(scene_run, ["html", "md"])
    report = (scene_run / "report.html").read_text(encoding="utf-8")
    detection = report[report.index('<section id="detection-rate">'):]
    detection = detection[:detection.index("</section>")]
    assert 'href="#failure-cases"' in detection
    assert '<section id="failure-cases">' in report
    run = RunDirectory(scene_run)
    pages = re.findall(r'href="(gallery/[^"]+\.html)"', report)
    assert sorted(pages) == sorted(f"gallery/{d}.html" for d in {e.detector for e in run.eval_jobs()})
    assert "base64" not in (scene_run / pages[0]).read_text(encoding="utf-8")
    missed_total = 0
    for page in pages:
        text = (scene_run / page).read_text(encoding="utf-8")
        sources = [html.unescape(s) for s in re.findall(r'<img src="([^"]+)"', text)]
        assert sources
        for src in sources:
            image = cv2.imread(str((scene_run / page).parent / src))
            assert image is not None and image.shape == (CROP_PX, CROP_PX, 3)
        for heading in re.findall(r"<h3 [^>]*>([^<]*)</h3>", text):
            shown = int(re.search(r"(\d+) shown", heading).group(1))
            assert shown <= 6
        missed_total += sum(int(n) for n in re.findall(r": (\d+) missed instances?", text))
    scored = sum(int(((m := run.matches(e))["kind"].eq("gt") & m["status"].eq("missed")).sum())
                 for e in run.eval_jobs())
    assert missed_total == scored  # the headings account for every missed instance of the match tables
    first = {p: (scene_run / p).read_bytes() for p in pages}
    crops = sorted((scene_run / "gallery").rglob("*.jpg"))
    before = {c: c.read_bytes() for c in crops}
    build_report(scene_run, ["html"])
    assert {p: (scene_run / p).read_bytes() for p in pages} == first
    assert {c: c.read_bytes() for c in sorted((scene_run / "gallery").rglob("*.jpg"))} == before
    summary = (scene_run / "summary.md").read_text(encoding="utf-8")
    assert "(#failure-cases)" in summary and "(gallery/proposed.html)" in summary
