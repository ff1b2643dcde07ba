"""CDnet folder reader on a small synthetic folder with known answers."""

from __future__ import annotations

import cv2
import numpy as np

from omnibench.camera.seam import Box
from omnibench.clips.classes import ClassMap
from omnibench.clips.convert import convert_clip
from omnibench.clips.formats.cdnet import motion_boxes, read_cdnet
from omnibench.clips.formats.native import read_native
from omnibench.clips.formats.options import ReadOptions
from omnibench.clips.formats.paths import PathRule
from omnibench.clips.loader import open_clip
from tests.clips.clips_factory import write_images


def _folder(tmp_path):
    folder = tmp_path / "highway"
    write_images(folder / "input", 6, (40, 30), pattern="in%06d.jpg", first=1)
    (folder / "groundtruth").mkdir()
    for n in range(1, 7):
        mask = np.full((30, 40), 85 if n < 3 else 0, np.uint8)
        if n >= 3:
            mask[4:10, 2 + n:12 + n] = 255      # a 10x6 vehicle moving right
            mask[20:22, 30:31] = 255            # a 2-pixel speck, below the area threshold
            mask[15:25, 20:24] = 170            # unknown motion: not an object
            mask[12, 0:40] = 50                 # shadow line
        cv2.imwrite(str(folder / "groundtruth" / f"gt{n:06d}.png"), mask)
    roi = np.zeros((30, 40), np.uint8)
    roi[:, 5:] = 255
    cv2.imwrite(str(folder / "ROI.bmp"), roi)
    (folder / "temporalROI.txt").write_text("3 6\n")
    return folder


def test_temporal_roi_labels_roi_and_objects(tmp_path):
    folder = _folder(tmp_path)
    clip = read_cdnet(folder, ReadOptions(class_map=ClassMap({"255": "vehicle"}), min_object_area_px=5))
    info = clip.info
    assert info.num_frames == 6 and info.frame_size == (40, 30) and info.projection == "perspective"
    assert info.evaluated_frames == (2, 6)  # "3 6" is 1-based inclusive
    assert info.has_track_ids is False and info.camera == {}
    assert clip.roi[0, 4] == 0 and clip.roi[0, 5] == 255
    assert clip.label_mask(0)[0, 0] == 85 and clip.label_mask(3)[12, 7] == 50
    assert sorted(clip.ground_truth) == [2, 3, 4, 5]
    for i in range(2, 6):
        (obj,) = clip.ground_truth[i]
        assert obj.box == Box(float(3 + i), 4.0, 10.0, 6.0) and obj.cls == "vehicle" and obj.track_id is None
        assert obj.distance_m is None  # perspective camera without calibration: never invented


def test_detected_by_layout_and_converted_to_native_with_labels(tmp_path):
    folder = _folder(tmp_path)
    clip = open_clip(folder)  # no manifest: the motion label defaults to "other"
    assert {o.cls for objs in clip.ground_truth.values() for o in objs} == {"other"}
    written = convert_clip(clip, tmp_path / "native" / "clip.omnibench.json", "native")
    assert (tmp_path / "native" / "labels" / "000005.png").is_file()
    native = read_native(written, ReadOptions(paths=PathRule(allow_outside=True)))  # the frames are in the CDnet folder
    assert native.ground_truth == clip.ground_truth
    assert native.info.evaluated_frames == (2, 6) and native.info.has_track_ids is False
    for i in range(6):
        assert np.array_equal(native.label_mask(i), clip.label_mask(i))
    assert np.array_equal(native.roi, clip.roi)
    assert [f.shape for f in native.frames()] == [(30, 40, 3)] * 6


def test_motion_boxes_are_eight_connected_components():
    mask = np.zeros((10, 10), np.uint8)
    mask[1, 1] = mask[2, 2] = 255      # diagonal neighbours: one component
    mask[6:9, 5:9] = 255
    assert motion_boxes(mask, 1) == [Box(1.0, 1.0, 2.0, 2.0), Box(5.0, 6.0, 4.0, 3.0)]
    assert motion_boxes(mask, 3) == [Box(5.0, 6.0, 4.0, 3.0)]
