"""UA-DETRAC XML reader (``docs/formats.md``): classes, ignored regions, visibility, round trip through MOT."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from omnibench.camera.seam import Box
from omnibench.cli import app
from omnibench.clips.convert import convert_clip
from omnibench.clips.formats.detrac import covered_fraction, read_detrac
from omnibench.clips.loader import detect_format, open_clip
from omnibench.clips.summary import summarize
from omnibench.config import EvaluationSettings
from omnibench.errors import OmnibenchError
from omnibench.evaluation.api import combine, evaluate_job
from tests.clips.clips_factory import write_images
from tests.evaluation.conftest import record

SIZE = (160, 90)
FRAMES = 6

XML = """<?xml version="1.0" encoding="utf-8"?>
<sequence name="MVI_00001">
  <sequence_attribute camera_state="unstable" sence_weather="sunny"/>
  <ignored_region>
    <box left="120" top="0" width="40" height="30"/>
  </ignored_region>
  {frames}
</sequence>
"""


def _frame(num: int) -> str:
    x = 10 + 4 * num
    bus = "" if num == 4 else """
      <target id="2">
        <box left="60" top="40" width="40" height="20"/>
        <attribute orientation="90" speed="0" trajectory_length="6" truncation_ratio="0.5" vehicle_type="bus"/>
        <occlusion>
          <region_overlap occlusion_id="1" occlusion_status="1" left="60" top="40" width="10" height="20"/>
          <region_overlap occlusion_id="3" occlusion_status="1" left="65" top="40" width="10" height="10"/>
        </occlusion>
      </target>"""
    return f"""<frame density="2" num="{num}">
    <target_list>
      <target id="1">
        <box left="{x}" top="50.5" width="20" height="10"/>
        <attribute orientation="10" speed="4" trajectory_length="6" truncation_ratio="0" vehicle_type="car"
                   color="Silver"/>
      </target>{bus}
    </target_list>
  </frame>"""


def detrac_sequence(root: Path, xml: str | None = None) -> Path:
    """``root/MVI_00001.xml`` with its image folder ``root/MVI_00001/img00001.jpg ...``."""
    write_images(root / "MVI_00001", FRAMES, SIZE, pattern="img%05d.jpg", first=1)
    path = root / "MVI_00001.xml"
    path.write_text(xml if xml is not None else XML.format(frames="\n  ".join(_frame(n) for n in range(1, FRAMES + 1))))
    return path


def test_detrac_classes_ignored_regions_and_visibility(tmp_path):
    path = detrac_sequence(tmp_path)
    assert detect_format(path) == "detrac"
    clip = open_clip(path)
    info = clip.info
    assert (info.clip_id, info.num_frames, info.frame_size, info.fps, info.has_track_ids) == (
        "MVI_00001", FRAMES, SIZE, 25.0, True)
    car = next(o for o in clip.objects(2) if o.track_id == 1)
    assert (car.cls, car.subclass, car.visibility, car.box.as_tuple()) == ("vehicle", "car", 1.0,
                                                                           (22.0, 50.5, 20.0, 10.0))  # frame num 3
    bus = next(o for o in clip.objects(0) if o.track_id == 2)
    # truncation 0.5; occluded: 10x20 plus the 5x10 part of the second region outside the first = 250 of 800 px
    assert bus.subclass == "bus" and bus.visibility == pytest.approx(0.5 * (1 - 250 / 800))
    assert not any(o.track_id == 2 for o in clip.objects(3))  # frame num 4 has no bus
    for f in range(FRAMES):  # the ignored region is an ignored object without identity in every frame
        regions = [o for o in clip.objects(f) if o.ignore]
        assert [(o.track_id, o.ignore_rule, o.box.as_tuple()) for o in regions] == [
            (None, "region", (120.0, 0.0, 40.0, 30.0))]
    s = summarize(clip)
    assert s.tracks == {"vehicle": 2, "other": 0} and s.ignored == {"other": FRAMES}


def test_covered_fraction_is_the_area_of_the_union():
    box = Box(0, 0, 10, 10)
    assert covered_fraction(box, []) == 0.0
    assert covered_fraction(box, [Box(0, 0, 5, 10), Box(0, 0, 5, 10)]) == pytest.approx(0.5)
    assert covered_fraction(box, [Box(0, 0, 6, 6), Box(4, 4, 6, 6)]) == pytest.approx((36 + 36 - 4) / 100)
    assert covered_fraction(box, [Box(-5, -5, 30, 30)]) == pytest.approx(1.0)
    assert covered_fraction(box, [Box(20, 20, 5, 5)]) == 0.0


def key(o):
    """Objects with ids first, by id."""
    return o.track_id is None, o.track_id or 0


def test_detrac_to_mot_and_back_keeps_every_count(tmp_path):
    src = read_detrac(detrac_sequence(tmp_path))
    result = CliRunner().invoke(app, ["clips", "convert", str(tmp_path / "MVI_00001.xml"), str(tmp_path / "mot"),
                                      "--to", "mot"])
    assert result.exit_code == 0, result.output
    mot = open_clip(tmp_path / "mot", allow_outside=True)  # converted: the frames stay beside the XML
    back = open_clip(convert_clip(mot, tmp_path / "back.omnibench.json", "native"))
    for clip in (mot, back):
        assert summarize(clip) == summarize(src)
        assert clip.info.has_track_ids and clip.info.num_frames == FRAMES
        for f in range(FRAMES):
            a, b = sorted(src.objects(f), key=key), sorted(clip.objects(f), key=key)
            assert [(o.track_id, o.cls, o.ignore, o.ignore_rule, o.box.as_tuple()) for o in a] == \
                   [(o.track_id, o.cls, o.ignore, o.ignore_rule, o.box.as_tuple()) for o in b]
            assert [o.visibility for o in a] == pytest.approx([o.visibility for o in b], abs=1e-3)


def test_predictions_in_an_ignored_region_are_not_false_positives(tmp_path):
    clip = read_detrac(detrac_sequence(tmp_path))
    dets = {f: [Box(10 + 4 * (f + 1), 50.5, 20, 10), Box(130, 5, 8, 8), Box(5, 5, 8, 8)] for f in range(FRAMES)}
    rec = record(dets, SIZE)
    settings = EvaluationSettings(warmup_frames=0, bootstrap=0)
    job = evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(), image_size=SIZE,
                       periodic=False, settings=settings, pixel=None, detector_label="d")
    fp = combine([job], settings).methods["d"].sections["false_positives"]
    assert (fp.tp, fp.fp, fp.ignored) == (FRAMES, FRAMES, FRAMES)  # the car; the box at (5, 5); the region's box


@pytest.mark.parametrize(("edit", "where", "what"), [
    (lambda x: x.replace('num="3"', 'num="9"'), ":", "outside the image sequence"),
    (lambda x: x.replace('vehicle_type="bus"', 'vehicle_type="tram"', 1), ":", "unknown class label 'tram'"),
    (lambda x: x.replace('left="60" top="40" width="40"', 'left="60" top="x" width="40"', 1), ":", "top='x'"),
    (lambda x: x.replace('truncation_ratio="0.5"', 'truncation_ratio="1.5"', 1), ":", "truncation_ratio"),
    (lambda x: x.replace('<target id="2">', '<target id="1">', 1), ":", "duplicate track id 1"),
    (lambda x: x.replace("<sequence ", "<sequences ").replace("</sequence>", "</sequences>"), ":",
     "root element is <sequences>"),
])
def test_bad_detrac_files_name_the_line(tmp_path, edit, where, what):
    text = edit(XML.format(frames="\n  ".join(_frame(n) for n in range(1, FRAMES + 1))))
    path = detrac_sequence(tmp_path, text)
    with pytest.raises(OmnibenchError) as err:
        read_detrac(path)
    assert str(path) + where in str(err.value) and what in str(err.value)


def test_detrac_without_frames_says_where_it_looked(tmp_path):
    path = tmp_path / "MVI_1.xml"
    path.write_text('<sequence name="MVI_1"></sequence>')
    with pytest.raises(OmnibenchError, match="cannot find the frames: no folder MVI_1/"):
        read_detrac(path)


@pytest.mark.parametrize(("head", "detrac"), [
    ('<?xml version="1.0" encoding="utf-8"?>\n<sequence name="a">', True),
    ("\ufeff<!-- exported -->\n<!-- twice -->\n<sequence>", True),
    ("<sequence/>", True),
    ('<?xml version="1.0"?>\n<annotations><version>1.1</version>', False),
    ("<!-- an unterminated comment <sequence>", False),
    ("<sequences>", False),
])
def test_detrac_files_are_told_from_cvat_by_their_root(tmp_path, head, detrac):
    path = tmp_path / "a.xml"
    path.write_text(head, encoding="utf-8")
    assert detect_format(path) == ("detrac" if detrac else "cvat")
