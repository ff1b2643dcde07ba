"""Real footage: the annotated MOT360 pedestrian, whose box crosses the ERP seam, keeps one id in every tracker.

The ground-truth boxes stand in for the detections, so only the tracker is under test.
"""

from pathlib import Path

import pytest

from omnibench.trackers.scenarios import ground_truth_stream, matched_ids

pytestmark = pytest.mark.data
MANIFEST = Path(__file__).resolve().parents[2] / "annotations" / "mot360_demo.yaml"


@pytest.fixture(scope="module")
def demo_clip(data_root):
    from omnibench.clips.loader import open_manifest

    return open_manifest(MANIFEST)


def test_annotated_pedestrian_keeps_one_id_across_the_seam(demo_clip, make_tracker):
    width = demo_clip.info.frame_size[0]
    seam_frames = [f for f in range(demo_clip.info.num_frames)
                   if any(o.box.crosses_seam(width) for o in demo_clip.objects(f))]
    assert len(seam_frames) >= 10
    tracker = make_tracker()
    tracker.reset(demo_clip.info)
    frames = list(ground_truth_stream(demo_clip))
    assert all(f.object_ids == (1,) for f in frames)
    states = [tracker.update(f.output) for f in frames]
    ids = matched_ids(frames, states)
    assert all(m == {1: 1} for m in ids[3:])  # sort confirms after min_hits
    assert all(len(s) == 1 for s in states[3:])
