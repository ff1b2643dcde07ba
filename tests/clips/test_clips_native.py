"""Native annotation format: exact round trips, sidecar, streamed frames, lazy labels."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.formats.native import SCHEMA_VERSION, read_native, write_native
from omnibench.clips.loader import open_clip
from omnibench.clips.model import ClipInfo, FrameConditions, GroundTruthObject
from omnibench.clips.motion import with_motion_state
from omnibench.errors import OmnibenchError
from tests.clips.clips_factory import moving_objects, native_clip, write_video


def test_round_trip_preserves_every_field(tmp_path):
    path = native_clip(tmp_path, num_frames=12)
    clip = read_native(path)
    written = moving_objects(12, (160, 80), periodic=True)
    assert clip.info.num_frames == 12 and clip.info.frame_size == (160, 80)
    assert clip.info.evaluated_frames == (2, 12) and clip.info.projection == "equirect"
    # every field, boxes stored to 1e-4 px and these are exact; the file has no motion state, so
    # reading fills it by the box rule (tracks with ids)
    assert all(o.moving is None for objs in written.values() for o in objs)
    assert clip.ground_truth == with_motion_state(clip.info, written)
    assert all(o.moving is not None for objs in clip.ground_truth.values() for o in objs)


def test_schema_is_versioned_and_one_row_per_object(tmp_path):
    path = native_clip(tmp_path, num_frames=5)
    text = path.read_text()
    doc = json.loads(text)
    assert doc["schema_version"] == SCHEMA_VERSION == 1
    rows = doc["objects"]["rows"]
    assert len(rows) == sum(len(v) for v in moving_objects(5, (160, 80), True).values())
    assert all(f"      {json.dumps(r)}" in text.splitlines() or f"      {json.dumps(r)}," in text.splitlines()
               for r in rows)


def test_parquet_sidecar_reads_back_the_same(tmp_path):
    path = native_clip(tmp_path, num_frames=12)
    clip = read_native(path)
    side = write_native(tmp_path / "side.omnibench.json", clip.info, clip.ground_truth, frames="frames.mkv",
                        parquet=True)
    assert (tmp_path / "side.objects.parquet").is_file()
    assert "rows" not in json.loads(side.read_text())["objects"]
    assert read_native(side).ground_truth == clip.ground_truth


def test_frames_stream_fresh_from_frame_zero(tmp_path):
    clip = read_native(native_clip(tmp_path, num_frames=6))
    first = [int(f[0, 0, 0]) for f in clip.frames()]
    again = [int(f[0, 0, 0]) for f in clip.frames()]
    assert first == again and len(first) == 6
    assert first[3] - first[0] == pytest.approx(3, abs=2)  # grey level follows the frame index


def test_image_folder_frames_and_label_masks_and_roi(tmp_path):
    size = (64, 32)
    native_clip(tmp_path, num_frames=4, size=size, frames="frames", projection="perspective")
    labels = tmp_path / "labels"
    labels.mkdir()
    for i in range(4):
        mask = np.zeros((32, 64), np.uint8)
        mask[5:10, i * 10:i * 10 + 8] = 255
        mask[0, :] = 85
        cv2.imwrite(str(labels / f"{i:06d}.png"), mask)
    roi = np.zeros((32, 64), np.uint8)
    roi[:, 10:] = 255
    clip = read_native(tmp_path / "clip.omnibench.json")
    path = write_native(tmp_path / "clip.omnibench.json", clip.info, clip.ground_truth, frames="frames",
                        labels="labels", roi=roi)
    clip = read_native(path)
    assert sum(1 for _ in clip.frames()) == 4
    m = clip.label_mask(2)
    assert m.shape == (32, 64) and m[6, 21] == 255 and m[0, 0] == 85 and m[6, 5] == 0
    assert np.array_equal(clip.roi, roi)


def test_seam_crossing_boxes_are_kept_whole(tmp_path):
    write_video(tmp_path / "v.mkv", 3, (100, 50))
    info = ClipInfo("seam", 10.0, (100, 50), 3, "equirect")
    gt = {0: (GroundTruthObject(1, "pedestrian", Box(95.0, 10.0, 12.0, 20.0)),),
          1: (GroundTruthObject(1, "pedestrian", Box(-3.0, 10.0, 12.0, 20.0)),)}  # left of 0: wraps to 97
    clip = read_native(write_native(tmp_path / "c.omnibench.json", info, gt, frames="v.mkv"))
    assert clip.ground_truth[0][0].box == Box(95.0, 10.0, 12.0, 20.0)
    assert clip.ground_truth[1][0].box == Box(97.0, 10.0, 12.0, 20.0)
    assert all(objs[0].box.crosses_seam(100) for objs in clip.ground_truth.values())


def test_open_clip_detects_native_file_and_folder(tmp_path):
    path = native_clip(tmp_path, num_frames=3)
    assert open_clip(path).info.clip_id == "synthetic-test"
    assert open_clip(tmp_path).info.num_frames == 3


def test_newer_schema_is_refused(tmp_path):
    path = native_clip(tmp_path, num_frames=3)
    doc = json.loads(path.read_text())
    doc["schema_version"] = SCHEMA_VERSION + 1
    path.write_text(json.dumps(doc))
    with pytest.raises(OmnibenchError, match="unsupported schema version 2"):
        read_native(path)


@pytest.mark.parametrize("via", ["native", "mot"])
def test_distance_from_calibrated_camera_only_when_not_annotated(tmp_path, via):
    from omnibench.camera.ground import GroundGeometry
    from omnibench.clips.convert import convert_clip

    write_video(tmp_path / "v.mkv", 2, (160, 80))
    info = ClipInfo("calibrated", 10.0, (160, 80), 2, "equirect", camera={"height_m": 3.0})
    below = Box(10.0, 50.0, 8.0, 12.0)  # bottom at row 62 of 80: below the horizon
    above = Box(30.0, 10.0, 8.0, 12.0)  # bottom at row 22: above the horizon, no ground point
    gt = {0: (GroundTruthObject(1, "pedestrian", below), GroundTruthObject(2, "pedestrian", above),
              GroundTruthObject(3, "vehicle", below, distance_m=99.0))}
    clip = read_native(write_native(tmp_path / "c.omnibench.json", info, gt, frames="v.mkv"))
    if via == "mot":
        clip = open_clip(convert_clip(clip, tmp_path / "mot", "mot").parent.parent, allow_outside=True)
    objs = {o.track_id: o for o in clip.objects(0)}
    expected = GroundGeometry(3.0, (160, 80)).box_distance(below)
    assert expected is not None and 0 < expected < 30
    assert objs[1].distance_m == pytest.approx(expected)
    assert objs[2].distance_m is None
    if via == "native":
        assert objs[3].distance_m == 99.0  # annotated distance wins (MOT cannot carry it)


def test_uncalibrated_camera_leaves_distance_unknown(tmp_path):
    clip = read_native(native_clip(tmp_path, num_frames=3))
    assert {o.distance_m for o in clip.objects(1) if o.track_id != 1} == {None}


def test_ground_truth_table_behaves_as_a_mapping(tmp_path):
    clip = read_native(native_clip(tmp_path, num_frames=5))
    gt = clip.ground_truth
    expected = with_motion_state(clip.info, moving_objects(5, (160, 80), periodic=True))
    assert len(gt) == 5 and list(gt) == [0, 1, 2, 3, 4] and 3 in gt and 9 not in gt
    assert dict(gt.items()) == expected and gt.get(9) is None and clip.objects(9) == ()
    with pytest.raises(KeyError):
        gt[9]


def _motion_and_conditions(tmp_path, parquet: bool):
    write_video(tmp_path / "frames.mkv", 4, (160, 80))
    info = ClipInfo("motion", 15.0, (160, 80), 4, "equirect")
    gt = {k: (GroundTruthObject(1, "pedestrian", Box(10.0, 20.0, 6.0, 18.0), moving=k < 2,
                                waiting_s=0.0 if k < 2 else round((k - 1) / 15.0, 4)),
              GroundTruthObject(2, "vehicle", Box(50.0, 30.0, 20.0, 10.0))) for k in range(4)}
    conditions = FrameConditions(np.array([0.0, 0.0125, 0.031, 0.0]), np.array([False, False, True, False]), 2, 0.02)
    path = write_native(tmp_path / "m.omnibench.json", info, gt, frames="frames.mkv", parquet=parquet,
                        frame_conditions=conditions)
    return path, gt, conditions


@pytest.mark.parametrize("parquet", [False, True])
def test_motion_state_and_frame_conditions_round_trip(tmp_path, parquet):
    path, gt, conditions = _motion_and_conditions(tmp_path, parquet)
    clip = read_native(path)
    assert dict(clip.ground_truth.items()) == gt  # carried state is kept, unknown (track 2) stays None
    assert clip.objects(3)[0].moving is False and clip.objects(3)[0].waiting_s == pytest.approx(0.1333)
    assert clip.objects(3)[1].moving is None and clip.objects(3)[1].waiting_s is None
    got = clip.frame_conditions
    assert got is not None and (got.window_frames, got.threshold) == (2, 0.02)
    assert got.light_change.tolist() == conditions.light_change.tolist()
    assert got.lighting_event.tolist() == [False, False, True, False]
    doc = json.loads(path.read_text())
    assert doc["frame_conditions"]["columns"] == ["frame", "light_change", "lighting_event"]
    assert doc["frame_conditions"]["rows"][2] == [2, 0.031, True]


def test_clip_without_frame_conditions_has_none(tmp_path):
    assert read_native(native_clip(tmp_path, num_frames=3)).frame_conditions is None


@pytest.mark.parametrize(("change", "match"), [
    (lambda d: d["frame_conditions"]["rows"].pop(), r"frame_conditions\.rows: must hold one row per frame \(4\)"),
    (lambda d: d["frame_conditions"]["rows"][1].__setitem__(1, -0.5), r"frame_conditions\.rows\[1\]"),
    (lambda d: d["frame_conditions"]["rows"][3].__setitem__(2, "yes"), r"frame_conditions\.rows\[3\]"),
    (lambda d: d["frame_conditions"].__setitem__("window_frames", 0), r"frame_conditions\.window_frames"),
    (lambda d: d["objects"]["rows"][0].__setitem__(-2, "maybe"), r"objects\.rows\[0\].*moving"),
    (lambda d: d["objects"]["rows"][2].__setitem__(-1, -1.0), r"objects\.rows\[2\].*waiting time"),
])
def test_bad_motion_or_conditions_is_one_clear_error(tmp_path, change, match):
    path, _, _ = _motion_and_conditions(tmp_path, parquet=False)
    doc = json.loads(path.read_text())
    assert doc["objects"]["columns"][-2:] == ["moving", "waiting_s"]
    change(doc)
    path.write_text(json.dumps(doc))
    with pytest.raises(OmnibenchError, match=match):
        read_native(path)
