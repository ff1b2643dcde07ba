"""Detection streams used to check trackers: ground truth as detections, blob merging, identity judging."""

import pytest

from omnibench.camera.seam import Box
from omnibench.clips.model import Clip, ClipInfo, GroundTruthObject
from omnibench.trackers.scenarios import MERGED, ground_truth_stream, merging_stream, point_stream


def test_ground_truth_stream_keeps_visible_objects_and_their_ids():
    info = ClipInfo(clip_id="gt", fps=10.0, frame_size=(1280, 640), num_frames=2, projection="equirect")
    gt = {0: (GroundTruthObject(4, "pedestrian", Box(1270.0, 100.0, 20.0, 40.0)),  # across the seam
              GroundTruthObject(5, "vehicle", Box(300.0, 200.0, 50.0, 30.0), visibility=0.2),
              GroundTruthObject(6, "vehicle", Box(500.0, 200.0, 50.0, 30.0), ignore=True)),
          1: (GroundTruthObject(4, "pedestrian", Box(2.0, 100.0, 20.0, 8.0)),)}
    clip = Clip(info=info, open_frames=lambda: iter(()), ground_truth=gt)
    frames = list(ground_truth_stream(clip, min_visibility=0.5))
    assert [f.object_ids for f in frames] == [(4,), (4,)]
    det = frames[0].output.detections[0]
    assert det.box == Box(1270.0, 100.0, 20.0, 40.0) and det.centre == pytest.approx((0.0, 120.0))
    assert frames[0].output.periodic and frames[0].output.image_size == (1280, 640)
    assert [f.object_ids for f in ground_truth_stream(clip, min_height=10)] == [(4, 5), ()]


def test_merging_stream_joins_overlapping_boxes_across_the_seam():
    base = list(point_stream({1: lambda t: (1275.0, 100.0), 2: lambda t: (8.0, 100.0), 3: lambda t: (600.0, 300.0)},
                             1, box_px=(20.0, 20.0)))
    (frame,) = merging_stream(base, 1280)
    assert frame.object_ids == (MERGED, 3)
    merged = frame.output.detections[0].box
    assert merged == Box(1265.0, 90.0, 33.0, 20.0)
