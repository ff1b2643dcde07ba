"""Real footage: the annotated MOT360 pedestrian, whose box crosses the ERP seam, keeps one id in every tracker.

The ground-truth boxes stand in for the detections, so only the tracker is under test.
"""

import os
from pathlib import Path

import pytest

from omnibench.detectors.base import Detection, DetectorOutput
from omnibench.trackers.scenarios import EMPTY_MASK

pytestmark = pytest.mark.data
MANIFEST = Path(__file__).resolve().parents[2] / "annotations" / "mot360_demo.yaml"


@pytest.fixture(scope="module")
def demo_clip():
    if not os.environ.get("OMNIBENCH_DATA"):
        pytest.skip("OMNIBENCH_DATA is not set (the real MOT360 demo clip lives there)")
    from omnibench.clips.loader import open_manifest

    return open_manifest(MANIFEST)


def _outputs(clip):
    width = clip.info.frame_size[0]
    for f in range(clip.info.num_frames):
        dets = []
        for obj in clip.objects(f):
            b = obj.box.normalised(width)
            cx, cy = b.centre
            dets.append(Detection(box=b, centre=(cx % width, cy), bottom_centre=(cx % width, b.y + b.h),
                                  contour_length=int(2 * (b.w + b.h)), area=b.area))
        yield DetectorOutput(f, EMPTY_MASK, tuple(dets), clip.info.frame_size, True)


def test_annotated_pedestrian_keeps_one_id_across_the_seam(demo_clip, make_tracker):
    width = demo_clip.info.frame_size[0]
    seam_frames = [f for f in range(demo_clip.info.num_frames)
                   if any(o.box.crosses_seam(width) for o in demo_clip.objects(f))]
    assert len(seam_frames) >= 10
    tracker = make_tracker()
    tracker.reset(demo_clip.info)
    ids = []
    for out in _outputs(demo_clip):
        states = tracker.update(out)
        ids.append({s.track_id for s in states if s.detection_index is not None})
    judged = ids[3:]  # sort confirms after min_hits
    assert all(m == {1} for m in judged)
