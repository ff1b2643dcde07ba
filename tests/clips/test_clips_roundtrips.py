"""Round trips between formats on synthetic annotations (``docs/formats.md``)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from omnibench.camera.seam import Box
from omnibench.cli import app
from omnibench.clips.convert import convert_clip
from omnibench.clips.formats.coco import read_coco, write_coco
from omnibench.clips.formats.cvat import read_cvat, write_cvat
from omnibench.clips.formats.mot import read_mot_results, write_mot, write_mot_results
from omnibench.clips.formats.native import read_native
from omnibench.clips.formats.options import ReadOptions
from omnibench.clips.loader import open_clip
from omnibench.clips.model import ClipInfo, GroundTruthObject
from omnibench.clips.motion import with_motion_state
from omnibench.errors import OmnibenchError
from tests.clips.clips_factory import native_clip, outside_allowed, same_objects, write_images, write_video


@pytest.mark.parametrize("projection", ["equirect", "perspective"])
def test_native_to_mot_to_native(tmp_path, projection):
    src = read_native(native_clip(tmp_path / "src", num_frames=12, projection=projection))
    gt_txt = convert_clip(src, tmp_path / "mot", "mot")
    assert gt_txt == tmp_path / "mot" / "gt" / "gt.txt"
    mot = open_clip(tmp_path / "mot", allow_outside=True)  # detected from gt/gt.txt + seqinfo.ini; frames in src/
    same_objects(src.ground_truth, mot.ground_truth, tol=1e-3, fields=("track_id", "cls", "ignore", "visibility"))
    back = read_native(convert_clip(mot, tmp_path / "back" / "clip.omnibench.json", "native"), outside_allowed())
    same_objects(src.ground_truth, back.ground_truth, tol=1e-3, fields=("track_id", "cls", "ignore", "visibility"))
    for a, b in ((src.info, mot.info), (src.info, back.info)):
        assert (a.num_frames, a.frame_size, a.fps, a.projection, a.evaluated_frames, a.exhaustive) == \
               (b.num_frames, b.frame_size, b.fps, b.projection, b.evaluated_frames, b.exhaustive)
    assert sum(1 for _ in back.frames()) == 12
    if projection == "equirect":
        assert any(o.box.crosses_seam(160) for objs in back.ground_truth.values() for o in objs)


def test_native_to_cvat_to_native(tmp_path):
    src = read_native(native_clip(tmp_path, num_frames=12))
    xml = convert_clip(src, tmp_path / "annotations.xml", "cvat")
    cvat = read_cvat(xml, ReadOptions(projection="equirect"))  # frames: the only video beside the XML
    same_objects(src.ground_truth, cvat.ground_truth, tol=0.0101, fields=("track_id", "cls", "ignore", "group_id",
                                                                         "subclass", "distance_m"))
    back = read_native(convert_clip(cvat, tmp_path / "back.omnibench.json", "native"))
    same_objects(src.ground_truth, back.ground_truth, tol=0.0101, fields=("track_id", "cls", "ignore"))
    assert back.info.num_frames == 12


def test_coco_written_reads_back_to_the_same_objects(tmp_path):
    size = (96, 48)
    write_images(tmp_path / "img", 6, size, pattern="frame_%04d.jpg", first=1)
    info = ClipInfo("coco-test", 12.5, size, 6, "perspective", evaluated_frames=(1, 6))
    gt = {0: (GroundTruthObject(3, "vehicle", Box(1.5, 2.25, 10.0, 5.0), distance_m=7.5, visibility=0.5),
              GroundTruthObject(4, "pedestrian", Box(50.0, 10.0, 4.0, 12.0), ignore=True, group_id=2)),
          5: (GroundTruthObject(3, "wheelchair", Box(60.125, 30.0, 8.0, 9.0), subclass="power"),)}
    names = [f"img/frame_{i + 1:04d}.jpg" for i in range(6)]
    path = write_coco(tmp_path / "instances.json", info, gt, image_files=names)
    clip = read_coco(path)
    gt = with_motion_state(info, gt)  # ids without a motion state: reading fills it by the box rule
    assert clip.ground_truth == gt
    assert clip.info.num_frames == 6 and clip.info.frame_size == size and clip.info.clip_id == "coco-test"
    assert clip.info.fps == 12.5 and clip.info.evaluated_frames == (1, 6)
    assert open_clip(path).ground_truth == gt  # detected as COCO


def test_coco_frame_order_from_file_names_and_instance_ids(tmp_path):
    write_images(tmp_path, 3, (32, 16), pattern="im_%d.png", first=8)
    doc = {"images": [{"id": 30, "file_name": "im_10.png", "width": 32, "height": 16},
                      {"id": 10, "file_name": "im_8.png", "width": 32, "height": 16},
                      {"id": 20, "file_name": "im_9.png", "width": 32, "height": 16}],
           "categories": [{"id": 1, "name": "car"}, {"id": 2, "name": "person"}],
           "annotations": [{"id": 1, "image_id": 30, "category_id": 1, "bbox": [1, 2, 3, 4], "instance_id": 5},
                           {"id": 2, "image_id": 10, "category_id": 2, "bbox": [5, 6, 7, 8], "instance_id": 6}]}
    import json

    (tmp_path / "a.json").write_text(json.dumps(doc))
    clip = read_coco(tmp_path / "a.json")
    assert clip.ground_truth[2] == (GroundTruthObject(5, "vehicle", Box(1, 2, 3, 4)),)
    assert clip.ground_truth[0] == (GroundTruthObject(6, "pedestrian", Box(5, 6, 7, 8)),)


def test_cvat_interpolates_between_keyframes_and_honours_outside(tmp_path):
    write_video(tmp_path / "v.avi", 10, (100, 50))
    (tmp_path / "a.xml").write_text("""<?xml version="1.0"?>
<annotations><version>1.1</version>
<meta><task><size>10</size><start_frame>0</start_frame></task></meta>
<track id="4" label="car">
  <box frame="0" outside="0" keyframe="1" xtl="10" ytl="10" xbr="20" ybr="20"/>
  <box frame="4" outside="0" keyframe="1" xtl="30" ytl="10" xbr="44" ybr="20"/>
  <box frame="6" outside="1" keyframe="1" xtl="30" ytl="10" xbr="44" ybr="20"/>
  <box frame="8" outside="0" keyframe="1" xtl="0" ytl="0" xbr="5" ybr="5"/>
</track>
<track id="5" label="person">
  <box frame="1" outside="0" keyframe="1" xtl="95" ytl="0" xbr="105" ybr="10"/>
  <box frame="3" outside="0" keyframe="1" xtl="5" ytl="0" xbr="15" ybr="10"/>
  <box frame="4" outside="1" keyframe="1" xtl="5" ytl="0" xbr="15" ybr="10"/>
</track>
</annotations>""")
    clip = read_cvat(tmp_path / "a.xml", ReadOptions(projection="equirect"))
    car = {f: [o.box for o in objs if o.track_id == 4] for f, objs in clip.ground_truth.items()}
    assert car[2] == [Box(20.0, 10.0, 12.0, 10.0)]  # halfway between frames 0 and 4
    assert car[5] == [Box(30.0, 10.0, 14.0, 10.0)]  # held up to the outside keyframe
    assert 6 not in car and 7 not in car           # outside: no objects at all on those frames
    assert car[9] == [Box(0.0, 0.0, 5.0, 5.0)]     # continues to the end of the task
    person = {f: [o.box for o in objs if o.track_id == 5] for f, objs in clip.ground_truth.items()}
    assert person[2] == [Box(0.0, 0.0, 10.0, 10.0)]  # interpolated the short way across the seam (95 -> 105 = 5)
    assert person[1][0].crosses_seam(100)
    assert person[4] == []  # outside from frame 4 (the car is still there)


def test_cvat_refuses_clips_without_track_ids(tmp_path):
    info = ClipInfo("x", 10.0, (10, 10), 2, "perspective", has_track_ids=False)
    with pytest.raises(OmnibenchError, match="no track ids"):
        write_cvat(tmp_path / "a.xml", info, {0: (GroundTruthObject(None, "vehicle", Box(0, 0, 1, 1)),)})


def test_tracker_results_round_trip(tmp_path):
    table = pd.DataFrame({"frame": [0, 0, 3], "track_id": [2, 1, 1], "x": [1.5, 10.0, 1279.0],
                          "y": [2.0, 3.0, 4.0], "w": [5.0, 6.0, 30.0], "h": [7.0, 8.0, 9.0], "conf": [0.9, 1.0, 0.5]})
    with_nan = pd.concat([table, pd.DataFrame({"frame": [4], "track_id": [3], "x": [np.nan], "y": [np.nan],
                                               "w": [np.nan], "h": [np.nan], "conf": [1.0]})])
    path = write_mot_results(tmp_path / "trk" / "data" / "seq.txt", with_nan)
    lines = path.read_text().splitlines()
    assert lines[0] == "1,1,10,3,6,8,1,-1,-1,-1" and len(lines) == 3  # sorted by frame and id, NaN row left out
    back = read_mot_results(path)
    expected = table.sort_values(["frame", "track_id"]).reset_index(drop=True)
    assert np.allclose(back[["x", "y", "w", "h", "conf"]].to_numpy(), expected[["x", "y", "w", "h", "conf"]].to_numpy())
    assert back["frame"].tolist() == [0, 0, 3] and back["track_id"].tolist() == [1, 2, 1]


def test_mot_files_load_in_motmetrics(tmp_path):
    import motmetrics as mm

    src = read_native(native_clip(tmp_path / "src", num_frames=6, projection="perspective"))
    write_mot(tmp_path / "mot", src.info, src.ground_truth)
    df = mm.io.loadtxt(str(tmp_path / "mot" / "gt" / "gt.txt"), fmt="mot15-2D")
    assert len(df) == sum(len(v) for v in src.ground_truth.values())
    assert sorted(df.index.get_level_values("FrameId").unique()) == list(range(1, 7))


def test_cli_convert_and_inspect(tmp_path):
    native_clip(tmp_path / "src", num_frames=6)
    runner = CliRunner()
    res = runner.invoke(app, ["clips", "convert", str(tmp_path / "src"), str(tmp_path / "seq"), "--to", "mot"])
    assert res.exit_code == 0, res.output
    assert "note: " in res.output and "names frames outside its folder" in res.output
    res = runner.invoke(app, ["clips", "inspect", str(tmp_path / "seq"), "--format", "mot", "--allow-outside"])
    assert res.exit_code == 0, res.output
    assert "frames      6" in res.output and "160x80" in res.output
    assert "evaluated   frames 3-6 (1-based, inclusive; 0-based [2, 6))" in res.output
    assert "vehicle: 6 boxes in 1 track" in res.output and "seam        " in res.output


@pytest.mark.parametrize("frames", ["frames.mkv", "frames"])
def test_cvat_written_by_convert_reads_back_without_a_manifest(tmp_path, frames):
    src = read_native(native_clip(tmp_path / "src", num_frames=12, frames=frames))  # equirect, evaluated 2..12
    result = CliRunner().invoke(app, ["clips", "convert", str(tmp_path / "src" / "clip.omnibench.json"),
                                      str(tmp_path / "elsewhere" / "tracks.xml"), "--to", "cvat"])
    assert result.exit_code == 0, result.output
    with pytest.raises(OmnibenchError, match="lies outside the dataset folder"):  # frames are not beside the XML
        open_clip(tmp_path / "elsewhere" / "tracks.xml")
    back = open_clip(tmp_path / "elsewhere" / "tracks.xml", allow_outside=True)  # read when the user says so
    assert any("lie outside the dataset folder" in w for w in back.warnings)
    a, b = src.info, back.info
    assert (a.num_frames, a.frame_size, a.fps, a.projection, a.evaluated_frames, a.exhaustive, dict(a.camera)) == \
           (b.num_frames, b.frame_size, b.fps, b.projection, b.evaluated_frames, b.exhaustive, dict(b.camera))
    same_objects(src.ground_truth, back.ground_truth, tol=0.0101,
                 fields=("track_id", "cls", "ignore", "ignore_rule", "group_id", "subclass", "distance_m"))
    assert sum(1 for _ in back.frames()) == 12
