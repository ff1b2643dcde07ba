"""The camera model of a clip from its ``ClipInfo.camera`` block."""

import numpy as np
import pytest

from omnibench.camera.calibration import DualFisheyeCalibration
from omnibench.camera.dualfisheye import ErpConverter
from omnibench.camera.ground import GroundGeometry
from omnibench.camera.perspective import PinholeCamera
from omnibench.camera.rotation import zenith_rotation
from omnibench.camera.seam import Box
from omnibench.clips.camera import calibration_for, converter_for, geometry_for, rotation_for
from omnibench.clips.model import ClipInfo
from omnibench.errors import OmnibenchError


def clip(projection, camera, frame_size=(1280, 640)):
    return ClipInfo("c1", 30.0, frame_size, 10, projection, camera=camera, source="clips/c1.json")


def test_360_clips_with_a_height_get_ground_geometry_at_the_asked_size():
    for projection in ("dual_fisheye", "equirect"):
        geometry = geometry_for(clip(projection, {"height_m": 3.0}), (1920, 960))
        assert isinstance(geometry, GroundGeometry)
        assert geometry.erp_size == (1920, 960) and geometry.height_m == 3.0
        assert geometry_for(clip(projection, {}), (1280, 640)) is None


def test_distances_agree_across_resolutions():
    info = clip("dual_fisheye", {"height_m": 3.0})
    small, large = geometry_for(info, (640, 320)), geometry_for(info, (1280, 640))
    box = Box(100.0, 200.0, 4.0, 150.0)
    assert small.box_distance(box.scaled(0.5, 0.5)) == pytest.approx(large.box_distance(box), rel=0.02)


def test_perspective_clips_need_a_full_ground_calibration():
    block = {"height_m": 6.0, "perspective": {"focal_px": 300.0, "tilt_deg": 15.0}}
    camera = geometry_for(clip("perspective", block, (320, 240)), (640, 480))
    assert isinstance(camera, PinholeCamera) and camera.focal_px == 600.0 and camera.frame_size == (640, 480)
    sized = {"height_m": 6.0, "perspective": {"focal_px": 300.0, "tilt_deg": 15.0, "frame_size": [640, 480]}}
    assert geometry_for(clip("perspective", sized, (320, 240)), (320, 240)).focal_px == 150.0
    assert geometry_for(clip("perspective", {"height_m": 6.0}, (320, 240)), (320, 240)) is None
    assert geometry_for(clip("perspective", {"perspective": {"focal_px": 300.0, "tilt_deg": 5}}), (320, 240)) is None


@pytest.mark.parametrize(
    ("projection", "block", "key"),
    [
        ("equirect", {"height_m": -3}, "camera.height_m"),
        ("equirect", {"height_m": "3 m"}, "camera.height_m"),
        ("perspective", {"height_m": 3, "perspective": {"focal": 3}}, "camera.perspective.focal"),
        ("perspective", {"height_m": 3, "perspective": {"focal_px": 0, "tilt_deg": 1}}, "camera.perspective.focal_px"),
    ],
)
def test_bad_blocks_name_the_clip_and_key(projection, block, key):
    with pytest.raises(OmnibenchError) as info:
        geometry_for(clip(projection, block), (320, 240))
    assert info.value.where == f"clips/c1.json {key}"


def test_lens_calibration_and_converter_of_a_clip():
    info = clip("dual_fisheye", {"lens": {"frame_size": [1920, 960], "front": {"r90": 430.0}}})
    calib = calibration_for(info)
    assert calib.frame_size == (1280, 640) and calib.front.r90 == pytest.approx(430.0 * 2 / 3)
    assert calibration_for(clip("dual_fisheye", {})) == DualFisheyeCalibration.default((1280, 640))
    with pytest.raises(OmnibenchError):
        calibration_for(clip("equirect", {}))
    with pytest.raises(OmnibenchError) as bad:
        calibration_for(clip("dual_fisheye", {"lens": {"front": {"r90": 0}}}))
    assert bad.value.where == "clips/c1.json camera.lens.front.r90"


def test_converter_for_applies_the_zenith_block():
    info = clip("dual_fisheye", {"zenith": {"pitch_deg": 3.0, "roll_deg": 1.0}})
    np.testing.assert_allclose(rotation_for(info), zenith_rotation(3.0, 1.0, 0.0))
    converter = converter_for(info, (640, 320))
    expected = ErpConverter(DualFisheyeCalibration.default((1280, 640)), (640, 320), rotation=zenith_rotation(3.0, 1.0))
    assert converter.maps[0] is expected.maps[0]
    assert rotation_for(clip("dual_fisheye", {})) is None


def test_a_fisheye_block_gives_perspective_clips_a_fisheye_ground_model():
    from omnibench.camera.fisheye import FisheyeCamera
    from omnibench.clips.camera import fisheye_converter_for, fisheye_for
    from omnibench.clips.distances import with_ground_distances
    from omnibench.clips.model import GroundTruthObject

    block = {"height_m": 6.0, "fisheye": {"radius_px": 480.0, "frame_size": [960, 960]}}
    info = clip("perspective", block, (960, 960))
    camera = geometry_for(info, (480, 480))
    assert isinstance(camera, FisheyeCamera) and camera.radius_px == 240.0 and camera.height_m == 6.0
    # a pole 6 m to the right of the camera foot: r = 240 px, theta = 45 deg, d = h tan 45 = 6 m
    gt = {0: (GroundTruthObject(1, "pedestrian", Box(720.0, 470.0, 4.0, 20.0)),)}
    assert with_ground_distances(info, gt)[0][0].distance_m == pytest.approx(6.0, rel=1e-3)
    assert geometry_for(clip("perspective", {"fisheye": {}}, (960, 960)), (960, 960)) is None
    assert fisheye_for(clip("perspective", {}, (960, 960))) is None
    assert fisheye_converter_for(info, (640, 320)).convert(np.zeros((960, 960, 3), np.uint8)).shape == (320, 640, 3)


@pytest.mark.parametrize(
    ("projection", "block", "where"),
    [
        ("equirect", {"fisheye": {}}, "clips/c1.json camera.fisheye"),
        ("perspective", {"fisheye": {}, "perspective": {}}, "clips/c1.json camera.fisheye"),
        ("perspective", {"fisheye": {"tilt_deg": -5}}, "clips/c1.json camera.fisheye.tilt_deg"),
        ("perspective", {"fisheye": {"lens": "x"}}, "clips/c1.json camera.fisheye.lens"),
        ("perspective", {"fisheye": []}, "clips/c1.json camera.fisheye"),
    ],
)
def test_bad_fisheye_blocks_name_the_key(projection, block, where):
    with pytest.raises(OmnibenchError) as exc:
        geometry_for(clip(projection, block, (960, 960)), (960, 960))
    assert exc.value.where == where
