"""Rotated boxes of an overhead fisheye clip: read from COCO, kept, converted, matched and drawn (``docs/formats.md``)."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pandas as pd
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.convert import convert_clip
from omnibench.clips.formats.coco import read_coco
from omnibench.clips.loader import open_clip
from omnibench.config import EvaluationSettings
from omnibench.errors import OmnibenchError
from omnibench.evaluation.api import combine, evaluate_job
from omnibench.reporting.render import GROUND_TRUTH_BGR, draw_overlay
from tests.evaluation.conftest import record

SIZE = (160, 160)
FRAMES = 4


def fisheye_clip(root):
    """An overhead fisheye sample: a bright disc, two people as CEPDOF-style rotated boxes ``[cx, cy, w, h, angle]``."""
    (root / "images").mkdir(parents=True)
    names = []
    for f in range(FRAMES):
        img = np.zeros((SIZE[1], SIZE[0], 3), np.uint8)
        cv2.circle(img, (80, 80), 78, (90, 90, 90), -1)
        names.append(f"Lunch1_{f + 1:06d}.jpg")
        cv2.imwrite(str(root / "images" / names[-1]), img)
    anns = []
    for f in range(FRAMES):
        anns.append({"id": 2 * f + 1, "image_id": f + 1, "category_id": 1, "track_id": 1,
                     "bbox": [40.0, 80.0, 40.0, 10.0, 90.0]})  # lying radially: upright on the image
        anns.append({"id": 2 * f + 2, "image_id": f + 1, "category_id": 1, "track_id": 2,
                     "bbox": [110.0 + f, 110.0, 30.0, 12.0, -45.0]})
    doc = {"images": [{"id": f + 1, "file_name": n, "width": SIZE[0], "height": SIZE[1]} for f, n in enumerate(names)],
           "annotations": anns, "categories": [{"id": 1, "name": "person"}]}
    path = root / "annotations.json"
    path.write_text(json.dumps(doc))
    return path


def test_rotated_boxes_are_read_kept_and_converted(tmp_path):
    clip = open_clip(fisheye_clip(tmp_path))
    person = next(o for o in clip.objects(0) if o.track_id == 1)
    assert (person.cls, person.angle_deg, person.box.as_tuple()) == ("pedestrian", 90.0, (20.0, 75.0, 40.0, 10.0))
    for to, dst in (("native", tmp_path / "n.omnibench.json"), ("coco", tmp_path / "c.json"),
                    ("cvat", tmp_path / "c.xml")):
        back = open_clip(convert_clip(clip, dst, to))
        for f in range(FRAMES):
            a, b = sorted(clip.objects(f), key=lambda o: o.track_id), sorted(back.objects(f), key=lambda o: o.track_id)
            assert [(o.track_id, o.angle_deg) for o in a] == [(o.track_id, pytest.approx(o.angle_deg)) for o in b], to
            assert np.allclose([o.box.as_tuple() for o in a], [o.box.as_tuple() for o in b], atol=0.01), to
    with pytest.raises(OmnibenchError, match="rotated boxes, which MOTChallenge files cannot hold"):
        convert_clip(clip, tmp_path / "mot", "mot")


def test_bad_rotated_bbox_names_the_annotation(tmp_path):
    path = fisheye_clip(tmp_path)
    doc = json.loads(path.read_text())
    doc["annotations"][0]["bbox"] = [1, 2, 3, 4, 5, 6]
    path.write_text(json.dumps(doc))
    with pytest.raises(OmnibenchError, match=r"rotated \[cx, cy, w, h, angle\]"):
        read_coco(path)


@pytest.mark.parametrize(("matching", "pred", "tp"), [
    ("iou", Box(35, 60, 10, 40), 1),  # the upright box the turned 40x10 is: IoU 1
    ("iou", Box(20, 75, 40, 10), 0),  # the unturned box: IoU 100 / 700
    ("centre_in_box", Box(52, 72, 4, 4), 0),  # centre (54, 74): inside the unturned box only
    ("centre_in_box", Box(38, 92, 4, 4), 1),  # centre (40, 94): inside the turned box only
])
def test_matching_uses_the_rotated_box(tmp_path, matching, pred, tp):
    clip = open_clip(fisheye_clip(tmp_path))
    dets = {f: [pred] for f in range(FRAMES)}
    rec = record(dets, SIZE)
    settings = EvaluationSettings(matching=matching, warmup_frames=0, bootstrap=0)
    job = evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(), image_size=SIZE,
                       periodic=False, settings=settings, pixel=None, detector_label="d")
    fp = combine([job], settings).methods["d"].sections["false_positives"]
    assert (fp.tp, fp.fp) == (tp * FRAMES, (1 - tp) * FRAMES)
    if matching == "iou" and tp:
        gt = job.match_table()
        assert gt.loc[(gt["kind"] == "gt") & (gt["det"] >= 0), "iou"].tolist() == pytest.approx([1.0] * FRAMES)


def test_overlay_draws_the_rotated_box(tmp_path):
    clip = open_clip(fisheye_clip(tmp_path))
    person = [o for o in clip.objects(0) if o.track_id == 1]
    empty = pd.DataFrame({c: [] for c in ("x", "y", "w", "h", "cx", "cy")})
    out = draw_overlay(np.zeros((SIZE[1], SIZE[0], 3), np.uint8), empty, None, tuple(person), (1.0, 1.0), False)
    drawn = np.all(out == np.array(GROUND_TRUTH_BGR, np.uint8), axis=2)
    assert drawn[60, 40] and drawn[100, 40]  # top and bottom edges of the upright (turned) box at x = 35..45
    assert not drawn[75, 20] and not drawn[75, 59]  # corners of the unturned 40x10 box stay empty
