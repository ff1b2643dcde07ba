"""The key-numbers row says why it has no detection rate within 25 m (``docs/metrics.md``): no calibration, or nothing that near."""

from __future__ import annotations

from omnibench.camera.seam import Box
from omnibench.clips.model import GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job
from omnibench.reporting.sections.detection_rate import no_rate_within
from tests.evaluation.conftest import make_clip, record

SETTINGS = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=0)


def _method(distance_m):
    box = Box(100, 100, 20, 40)
    clip = make_clip({f: [GroundTruthObject(1, "pedestrian", box, distance_m=distance_m)] for f in range(5)},
                     num_frames=5)
    rec = record({f: [box] for f in range(5)}, (1000, 500))
    job = evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500), periodic=False,
                       settings=SETTINGS, pixel=None, detector_label="d")
    return combine([job], SETTINGS).methods["d"]


def test_no_distances_points_to_the_camera_block():
    text = no_rate_within(_method(None), 25.0)  # a clip without camera: every instance in the unknown bin
    assert text.startswith("distances unknown (no camera calibration") and "camera block with height_m" in text


def test_distances_beyond_the_range_say_so():
    assert no_rate_within(_method(40.0), 25.0) == "no ground truth within 25 m"
