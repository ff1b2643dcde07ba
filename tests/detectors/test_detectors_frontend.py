"""The shared front end: gamma LUT ([P] Eqs. 1–2), ERP conversion, sizes, errors."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from omnibench.clips.camera import converter_for
from omnibench.clips.model import ClipInfo
from omnibench.detectors.frontend import DEFAULT_ERP_WIDTH, FrontEnd, apply_lut, gamma_lut, pair_lut
from omnibench.errors import OmnibenchError


@pytest.mark.parametrize("gamma", [0.5, 1.0, 1.5, 2.0, 2.2])
def test_gamma_lut_is_monotone_and_fixes_the_ends(gamma):
    lut = gamma_lut(gamma)
    assert lut.dtype == np.uint8 and lut.shape == (256,)
    assert lut[0] == 0 and lut[255] == 255
    assert np.all(np.diff(lut.astype(int)) >= 0)


def test_gamma_lut_identity_at_one_and_brightens_above_one():
    assert np.array_equal(gamma_lut(1.0), np.arange(256))
    assert np.all(gamma_lut(1.5)[1:255] >= np.arange(1, 255)) and np.all(gamma_lut(1.5)[1:250] > np.arange(1, 250))
    assert gamma_lut(2.0)[64] == round(255 * (64 / 255) ** 0.5)


@pytest.mark.parametrize("gamma", [0.0, -1.0])
def test_gamma_must_be_positive(gamma):
    with pytest.raises(OmnibenchError, match="gamma"):
        gamma_lut(gamma)


@pytest.mark.parametrize("gamma", [0.5, 1.5, 2.2])
@pytest.mark.parametrize("shape", [(48, 64, 3), (7, 5, 3), (9, 11), (1, 1)])
def test_two_byte_lut_gives_the_bytes_of_cv2_lut(gamma, shape):
    rng = np.random.default_rng(len(shape) + shape[0])
    frame = rng.integers(0, 256, shape, dtype=np.uint8)
    lut = gamma_lut(gamma)
    expected = cv2.LUT(frame, lut)
    got = apply_lut(frame, lut, pair_lut(lut))
    assert got.shape == frame.shape and got.dtype == np.uint8 and np.array_equal(got, expected)
    out = np.zeros(shape, np.uint8)
    assert apply_lut(frame, lut, pair_lut(lut), out) is out and np.array_equal(out, expected)


def test_two_byte_lut_reads_strided_frames_and_covers_every_pair():
    lut = gamma_lut(1.5)
    codes = np.arange(65536, dtype=np.uint16).view(np.uint8).reshape(256, 256, 2)
    assert np.array_equal(apply_lut(codes, lut, pair_lut(lut)), lut[codes])
    strided = np.random.default_rng(9).integers(0, 256, (40, 60, 3), dtype=np.uint8)[::2, 1::3]
    assert np.array_equal(apply_lut(strided, lut, pair_lut(lut)), cv2.LUT(strided, lut))


def test_a_gamma_corrected_processing_image_is_new_at_every_frame():
    """Look-ahead detectors keep processing images: a frame used as is must not share a buffer."""
    front = FrontEnd(gamma=1.5)
    front.reset(ClipInfo("p", 10.0, (40, 30), 2, "perspective"))
    first, _ = front.prepare(_frame(40, 30, seed=1), 0)
    kept = first.copy()
    second, _ = front.prepare(_frame(40, 30, seed=2), 1)
    assert second is not first and np.array_equal(first, kept)


def _frame(width, height, seed=0):
    return np.random.default_rng(seed).integers(0, 256, (height, width, 3), dtype=np.uint8)


def test_equirect_frames_are_used_as_is_unless_a_width_is_asked():
    info = ClipInfo("e", 10.0, (320, 160), 1, "equirect")
    frame = _frame(320, 160)
    front = FrontEnd(gamma=1.0)
    front.reset(info)
    image, times = front.prepare(frame, 0)
    assert image is frame and front.periodic and front.image_size == (320, 160)
    assert set(times) == {"gamma", "erp", "resize"}
    sized = FrontEnd(gamma=1.5, processing_width=160)
    sized.reset(info)
    image, _ = sized.prepare(frame, 0)
    expected = cv2.resize(cv2.LUT(frame, gamma_lut(1.5)), (160, 80), interpolation=cv2.INTER_AREA)
    assert np.array_equal(image, expected) and sized.image_size == (160, 80)


def test_perspective_frames_are_resized_to_the_processing_width_keeping_their_aspect():
    info = ClipInfo("p", 10.0, (120, 90), 1, "perspective")
    frame = _frame(120, 90)
    plain = FrontEnd(gamma=1.5, grayscale=True)
    plain.reset(info)
    image, times = plain.prepare(frame, 0)
    expected = cv2.cvtColor(cv2.LUT(frame, gamma_lut(1.5)), cv2.COLOR_BGR2GRAY)
    assert np.array_equal(image, expected) and not plain.periodic and "grayscale" in times
    assert plain.image_size == (120, 90)
    front = FrontEnd(gamma=1.5, processing_width=64, grayscale=True)
    front.reset(info)
    image, _ = front.prepare(frame, 0)
    expected = cv2.cvtColor(cv2.resize(cv2.LUT(frame, gamma_lut(1.5)), (64, 48), interpolation=cv2.INTER_AREA),
                            cv2.COLOR_BGR2GRAY)
    assert image.shape == (48, 64) and front.image_size == (64, 48) and not front.periodic
    assert np.array_equal(image, expected)


def test_dual_fisheye_goes_through_the_camera_converter_after_gamma():
    info = ClipInfo("df", 10.0, (640, 320), 1, "dual_fisheye")
    frame = _frame(640, 320, seed=1)
    front = FrontEnd(gamma=1.5)
    front.reset(info)
    image, times = front.prepare(frame, 0)
    width = DEFAULT_ERP_WIDTH
    expected = converter_for(info, (width, width // 2)).convert(cv2.LUT(frame, gamma_lut(1.5)))
    assert image.shape == (width // 2, width, 3) and np.array_equal(image, expected)
    assert front.periodic and times["erp"] > 0
    kept = image.copy()
    later, _ = front.prepare(_frame(640, 320, seed=2), 1)
    assert later is not image and np.array_equal(image, kept)


def test_wrong_frame_size_names_the_clip_and_frame():
    front = FrontEnd()
    front.reset(ClipInfo("e", 10.0, (320, 160), 1, "equirect", source="clips/e.mkv"))
    with pytest.raises(OmnibenchError, match=r"clips/e.mkv frame 7"):
        front.prepare(_frame(100, 50), 7)


def test_prepare_before_reset_is_an_error():
    with pytest.raises(OmnibenchError, match="reset"):
        FrontEnd().prepare(_frame(10, 5), 0)
