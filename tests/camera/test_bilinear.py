"""The compiled bilinear remap returns ``cv2.remap``'s bytes (``docs/gmm.md``, ``docs/reconstructions.md#lens-model``).

:class:`omnibench.camera.bilinear.FixedPointRemap` must equal
``cv2.remap(src, map1, map2, INTER_LINEAR, BORDER_CONSTANT)`` on every pixel: every
fraction code, neighbours outside the image on each side, the image's last row and
column, output sizes that are not a multiple of the vector width, and the front end's
own dual-fisheye maps.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from omnibench.camera import bilinear, dualfisheye
from omnibench.camera.bilinear import LANES, FixedPointRemap, compiled_loop, unavailable_reason
from omnibench.camera.calibration import DualFisheyeCalibration
from omnibench.camera.dualfisheye import ErpConverter
from omnibench.camera.fisheye import FisheyeCamera, FisheyeConverter
from omnibench.camera.rotation import rotation_key, zenith_rotation


def _reference(src: np.ndarray, map1: np.ndarray, map2: np.ndarray) -> np.ndarray:
    return cv2.remap(src, map1, map2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)


def _random_maps(rng, out_shape, src_shape, spill: float = 3.0):
    height, width = src_shape
    map_x = rng.uniform(-spill, width - 1 + spill, out_shape).astype(np.float32)
    map_y = rng.uniform(-spill, height - 1 + spill, out_shape).astype(np.float32)
    return cv2.convertMaps(map_x, map_y, cv2.CV_16SC2)


def test_the_compiled_loop_builds_here():
    """CI runs on the pinned llvmlite: the fast path must be the one under test, not the fallback."""
    assert compiled_loop() is not None
    assert unavailable_reason() is None


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize(("src_shape", "out_shape"), [
    ((37, 53), (29, 41)), ((64, 64), (64, 64)), ((5, 7), (3, 3)), ((480, 640), (333, 517)), ((2, 2), (9, 13)),
])
def test_random_maps_equal_cv2_remap(seed, src_shape, out_shape):
    rng = np.random.default_rng(seed)
    src = rng.integers(0, 256, (*src_shape, 3), dtype=np.uint8)
    map1, map2 = _random_maps(rng, out_shape, src_shape)
    assert np.array_equal(FixedPointRemap(map1, map2, src_shape)(src), _reference(src, map1, map2))


def test_every_fraction_code_equals_cv2_remap():
    rng = np.random.default_rng(7)
    src = rng.integers(0, 256, (40, 40, 3), dtype=np.uint8)
    codes = np.arange(1024, dtype=np.uint16).reshape(32, 32)
    map1 = rng.integers(0, 39, (32, 32, 2)).astype(np.int16)
    assert np.array_equal(FixedPointRemap(map1, codes, (40, 40))(src), _reference(src, map1, codes))


def test_extreme_values_round_like_opencv():
    """All-255 and alternating 0/255 neighbours: the sums reach 255 * 1024 and every rounding case."""
    rng = np.random.default_rng(3)
    for src in (np.full((16, 16, 3), 255, np.uint8),
                (np.indices((16, 16)).sum(axis=0) % 2 * 255).astype(np.uint8)[..., None].repeat(3, axis=2)):
        map1, map2 = _random_maps(rng, (24, 24), (16, 16), spill=1.0)
        assert np.array_equal(FixedPointRemap(map1, map2, (16, 16))(src), _reference(src, map1, map2))


def test_the_last_row_and_column_of_the_source_are_read_like_opencv():
    rng = np.random.default_rng(11)
    src = rng.integers(0, 256, (20, 30, 3), dtype=np.uint8)
    xs, ys = np.meshgrid(np.linspace(27.5, 29.99, 16), np.linspace(17.5, 19.99, 16))
    map1, map2 = cv2.convertMaps(xs.astype(np.float32), ys.astype(np.float32), cv2.CV_16SC2)
    assert np.array_equal(FixedPointRemap(map1, map2, (20, 30))(src), _reference(src, map1, map2))


@pytest.mark.parametrize("rotation", [None, zenith_rotation(4.0, -2.5)])
def test_front_end_dual_fisheye_maps_equal_cv2_remap(rotation):
    calib = DualFisheyeCalibration.default((1280, 640))
    converter = ErpConverter(calib, (1280, 640), rotation=rotation)
    frame = np.random.default_rng(5).integers(0, 256, (640, 1280, 3), dtype=np.uint8)
    erp = converter.convert(frame)
    assert erp.flags.c_contiguous and erp.shape == (640, 1280, 3)
    assert np.array_equal(erp, _reference(frame, *converter.maps))


def test_each_call_returns_a_new_image():
    rng = np.random.default_rng(2)
    src = rng.integers(0, 256, (30, 30, 3), dtype=np.uint8)
    remap = FixedPointRemap(*_random_maps(rng, (16, 16), (30, 30)), (30, 30))
    first = remap(src)
    second = remap(255 - src)
    assert not np.shares_memory(first, second)
    assert np.array_equal(first, remap(src))


def test_non_contiguous_sources_and_other_types_give_cv2_remap_results():
    rng = np.random.default_rng(4)
    wide = rng.integers(0, 256, (30, 60, 3), dtype=np.uint8)
    map1, map2 = _random_maps(rng, (17, 19), (30, 30))
    remap = FixedPointRemap(map1, map2, (30, 30))
    view = wide[:, ::2]
    assert np.array_equal(remap(view), _reference(np.ascontiguousarray(view), map1, map2))
    grey = wide[:, :30, 0].copy()
    assert np.array_equal(remap(grey), _reference(grey, map1, map2))
    floats = wide[:, :30].astype(np.float32)
    assert np.array_equal(remap(floats), _reference(floats, map1, map2))


def test_without_the_compiled_loop_the_result_is_cv2_remap(monkeypatch):
    rng = np.random.default_rng(9)
    src = rng.integers(0, 256, (33, 47, 3), dtype=np.uint8)
    map1, map2 = _random_maps(rng, (21, 8 * LANES + 3), (33, 47))
    fast = FixedPointRemap(map1, map2, (33, 47))(src)
    monkeypatch.setattr(bilinear, "compiled_loop", lambda: None)
    assert np.array_equal(FixedPointRemap(map1, map2, (33, 47))(src), fast)


@pytest.mark.parametrize("rotation", [None, zenith_rotation(3.0, 2.0)])
def test_erp_to_fisheye_equals_cv2_remap_of_the_padded_erp(rotation):
    """The renderer's ERP -> dual-fisheye resampling keeps its bytes (the synthetic clips do not change)."""
    calib = DualFisheyeCalibration.default((1280, 640))
    erp = np.random.default_rng(6).integers(0, 256, (320, 640, 3), dtype=np.uint8)
    pad = 2
    padded = cv2.copyMakeBorder(cv2.copyMakeBorder(erp, 0, 0, pad, pad, cv2.BORDER_WRAP), pad, pad, 0, 0,
                                cv2.BORDER_REPLICATE)
    maps = dualfisheye._inverse_maps(calib, (640, 320), rotation_key(rotation), pad)
    assert np.array_equal(dualfisheye.erp_to_fisheye(erp, calib, rotation), _reference(padded, *maps))


@pytest.mark.parametrize(("view", "options"), [("erp", {}), ("perspective", {"focal_px": 300.0, "tilt_deg": 20.0})])
def test_fisheye_converter_equals_cv2_remap(view, options):
    camera = FisheyeCamera((960, 960), 479.5, 479.5, 480.0, height_m=6.0)
    converter = FisheyeConverter(camera, (800, 400), view=view, **options)
    frame = np.random.default_rng(8).integers(0, 256, (960, 960, 3), dtype=np.uint8)
    assert np.array_equal(converter.convert(frame), _reference(frame, *converter._maps))
