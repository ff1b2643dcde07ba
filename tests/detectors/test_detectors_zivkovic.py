"""The compiled Zivkovic GMM (``gmm: fast``) against OpenCV's MOG2 (``docs/gmm.md``).

Known-answer sequences (static scene, moving square, global brightness step, modes
pruned and replaced) in grey and colour with K = 3 and 5: the masks must be equal to
``cv2.createBackgroundSubtractorMOG2``'s pixel for pixel, frame for frame, and so must
the background image OpenCV derives from the weights and means.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from omnibench import registry
from omnibench.detectors.zivkovic import ZivkovicGMM
from omnibench.detectors.zivkovic_kernel import BELOW_ONE, _one_mode_colour, _single_mode_steps
from omnibench.errors import OmnibenchError
from tests.detectors.detector_scenes import equirect_info, scene_frames

H, W = 48, 64


@pytest.fixture(autouse=True)
def one_thread():
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    yield
    cv2.setNumThreads(threads)


def _textured(rng: np.random.Generator, channels: int) -> np.ndarray:
    coarse = rng.integers(0, 256, (H // 8, W // 8, channels), dtype=np.uint8)
    image = cv2.resize(coarse, (W, H), interpolation=cv2.INTER_CUBIC)
    return image.reshape(H, W, channels) if channels == 3 else image


def _noisy(base: np.ndarray, rng: np.random.Generator, sigma: float = 3.0) -> np.ndarray:
    return np.clip(base + rng.normal(0.0, sigma, base.shape), 0, 255).astype(np.uint8)


def static_scene(channels: int, n: int = 60):
    rng = np.random.default_rng(1)
    base = _textured(rng, channels).astype(np.float64)
    return [_noisy(base, rng) for _ in range(n)]


def square_x(t: int) -> int | None:
    """Left edge of the 12 x 12 square at frame ``t`` (from frame 20 on, 2 px per frame, wrapping)."""
    return None if t < 20 else (2 * (t - 20)) % (W - 12)


def moving_square(channels: int, n: int = 80):
    rng = np.random.default_rng(2)
    base = _textured(rng, channels).astype(np.float64) * 0.5  # darker than the square everywhere
    frames = []
    for t in range(n):
        frame = _noisy(base, rng)
        x = square_x(t)
        if x is not None:
            frame[18:30, x:x + 12] = 230 if channels == 1 else (230, 60, 120)
        frames.append(frame)
    return frames


def brightness_step(channels: int, n: int = 80):
    """+70 grey levels from frame 30 on: every pixel is foreground, then re-learned."""
    rng = np.random.default_rng(3)
    base = _textured(rng, channels).astype(np.float64) * 0.6
    return [_noisy(base + (70.0 if t >= 30 else 0.0), rng) for t in range(n)]


def churn(channels: int, n: int = 120):
    """Flicker, square, brightness jumps and frames of pure noise: modes are created, pruned and replaced."""
    rng = np.random.default_rng(4)
    base = _textured(rng, channels).astype(np.float64)
    frames = []
    for t in range(n):
        frame = base + rng.normal(0.0, 6.0, base.shape)
        if t % 17 == 5:
            frame += 60.0
        frame[10:30, (3 * t) % 50:(3 * t) % 50 + 15] = rng.integers(0, 256)
        if t % 7 == 0:
            frame = rng.integers(0, 256, base.shape)
        frames.append(np.clip(frame, 0, 255).astype(np.uint8))
    return frames


def shadowed(channels: int, n: int = 60):
    """A static scene with a region darkened to 65 % (a shadow) and one brightened (not)."""
    rng = np.random.default_rng(5)
    base = _textured(rng, channels).astype(np.float64) * 0.5 + 100.0
    frames = []
    for t in range(n):
        frame = base.copy()
        if t >= 30:
            frame[5:25, 5:30] *= 0.65
            frame[30:45, 35:60] *= 1.4
        frames.append(_noisy(frame, rng, 1.5))
    return frames


SEQUENCES = {"static": static_scene, "moving_square": moving_square, "brightness_step": brightness_step,
             "churn": churn}


def _pair(k: int, history: int = 500, shadows: bool = False, ratio: float = 0.9, tb: float = 16.0):
    reference = cv2.createBackgroundSubtractorMOG2(history, tb, shadows)
    reference.setNMixtures(k)
    reference.setBackgroundRatio(ratio)
    return reference, ZivkovicGMM(history, tb, shadows, n_mixtures=k, background_ratio=ratio)


def _assert_same(frames, reference, ours, rate: float = -1.0) -> list[np.ndarray]:
    masks = []
    for t, frame in enumerate(frames):
        expected = reference.apply(frame, learningRate=rate)
        got = ours.apply(frame, rate)
        assert got.shape == expected.shape and got.dtype == np.uint8
        differ = int(np.count_nonzero(got != expected))
        assert differ == 0, f"frame {t}: {differ} pixels differ"
        masks.append(got)
    return masks


def _background_image(model: ZivkovicGMM) -> np.ndarray:
    """OpenCV's ``getBackgroundImage``: weighted mean of the modes up to cumulative weight > TB."""
    k, pixels = model.weight.shape
    out = np.zeros((pixels, 3), np.uint8)
    for p in range(pixels):
        acc = np.zeros(3, np.float32)
        total = np.float32(0)
        for m in range(model.used[p]):
            acc += model.weight[m, p] * model.mean[m, :, p]
            total += model.weight[m, p]
            if total > np.float32(model.background_ratio):
                break
        out[p] = (acc * (np.float32(1) / total)).round().clip(0, 255)
    return out.reshape(H, W, 3)


@pytest.mark.parametrize("k", [3, 5])
@pytest.mark.parametrize("channels", [1, 3])
@pytest.mark.parametrize("sequence", sorted(SEQUENCES))
def test_masks_equal_opencv_mog2(sequence, channels, k):
    reference, ours = _pair(k, history=50)
    _assert_same(SEQUENCES[sequence](channels), reference, ours)


@pytest.mark.parametrize("k", [3, 5])
def test_model_state_equals_opencv_background_image(k):
    reference, ours = _pair(k, history=30)
    _assert_same(churn(3), reference, ours)
    expected = reference.getBackgroundImage()
    assert np.abs(_background_image(ours).astype(int) - expected).max() <= 1


def test_known_answers_of_a_static_scene():
    frames = static_scene(3)
    reference, ours = _pair(5)
    masks = _assert_same(frames, reference, ours)
    assert (masks[0] == 255).all()  # an empty model explains nothing
    assert all((m == 0).mean() > 0.99 for m in masks[5:])


def test_known_answers_of_a_moving_square_and_a_brightness_step():
    masks = _assert_same(moving_square(1), *_pair(3))
    for t in range(20, 46):  # first pass: the columns it covers since <= 2 frames are foreground ...
        x = square_x(t)
        assert (masks[t][18:30, x + 8:x + 12] == 255).all(), t  # ... the rows away from it background
        assert (masks[t][40:, :] == 0).mean() > 0.98, t
    masks = _assert_same(brightness_step(3), *_pair(5, history=50))
    assert (masks[30] == 255).mean() > 0.95 and (masks[-1] == 0).mean() > 0.95


@pytest.mark.parametrize("channels", [1, 3])
def test_shadow_labels_equal_opencv(channels):
    reference, ours = _pair(5, history=40, shadows=True)
    masks = _assert_same(shadowed(channels), reference, ours)
    assert (masks[31][8:22, 8:27] == 127).mean() > 0.9
    assert (masks[31][33:42, 38:57] == 255).mean() > 0.9


@pytest.mark.parametrize("rate", [0.0, 0.01, 0.2, 1.0])
def test_fixed_learning_rates_equal_opencv(rate):
    reference, ours = _pair(5, history=100)
    _assert_same(churn(3, 50), reference, ours, rate)


@pytest.mark.parametrize("ratio", [0.5, 0.7])
def test_other_background_ratios_and_thresholds_equal_opencv(ratio):
    reference, ours = _pair(4, history=60, ratio=ratio, tb=9.0)
    _assert_same(churn(3, 60), reference, ours)


def test_learning_rate_schedule_and_restart_on_new_size():
    model = ZivkovicGMM(history=10)
    frame = np.zeros((4, 6), np.uint8)
    rates = []
    for _ in range(8):
        model.apply(frame)
        rates.append(model.learning_rate(-1.0))
    assert rates == [1 / 2, 1 / 4, 1 / 6, 1 / 8, 1 / 10, 1 / 10, 1 / 10, 1 / 10]
    mask = model.apply(np.zeros((5, 6), np.uint8))
    assert model.nframes == 1 and (mask == 255).all()


def test_float_frames_equal_opencv():
    reference, ours = _pair(3, history=40)
    _assert_same([f.astype(np.float32) * np.float32(0.75) for f in churn(3, 40)], reference, ours)


def test_unsupported_inputs_are_errors():
    with pytest.raises(OmnibenchError, match="image"):
        ZivkovicGMM().apply(np.zeros((4, 4), np.float64))
    with pytest.raises(OmnibenchError, match="shape"):
        ZivkovicGMM().apply(np.zeros((4, 4, 4), np.uint8))
    with pytest.raises(OmnibenchError, match="n_mixtures"):
        ZivkovicGMM(n_mixtures=0)


@pytest.mark.parametrize("grayscale", [False, True])
def test_proposed_fast_detects_what_proposed_zivkovic_detects(grayscale):
    frames, _ = scene_frames(40, boxes=[(5, 40, 70, 3), (0, 250, 100, -2)])
    outputs = {}
    for gmm in ("zivkovic", "fast"):
        detector = registry.detectors.create("proposed", {"gmm": gmm, "grayscale": grayscale, "n_mixtures": 3})
        detector.reset(equirect_info())
        outputs[gmm] = [detector.process(frame, i) for i, frame in enumerate(frames)]
    for ours, theirs in zip(outputs["fast"], outputs["zivkovic"], strict=True):
        assert np.array_equal(ours.mask, theirs.mask)
        assert ours.detections == theirs.detections
    assert sum(len(o.detections) for o in outputs["fast"][10:]) >= 30


def test_a_renormalised_single_weight_is_one_or_the_float32_below_one():
    """``w * (1 / w)`` in float32 is 1 or :data:`BELOW_ONE` for every mantissa (so for every normal ``w``).

    The one-mode pass of the kernel relies on it (``_single_mode_steps``); scaling ``w`` by a
    power of two scales ``1 / w`` inversely and leaves the product unchanged, so the 2**23
    mantissas of [1, 2) cover every normal weight.
    """
    w = (np.arange(2**23, dtype=np.uint32) | np.uint32(0x3F800000)).view(np.float32)
    assert set(np.unique(w * (np.float32(1.0) / w)).tolist()) == {float(BELOW_ONE), 1.0}


def test_weights_that_are_neither_one_nor_below_one_are_left_to_the_full_update():
    """The one-mode pass updates a one-mode pixel only if its weight is 1 or BELOW_ONE; any other goes to the full path."""
    f32 = np.float32
    weights = np.array([1.0, BELOW_ONE, 0.75], f32)
    image = np.full(9, 100, np.uint8)
    variance, means = np.full(3, 10.0, f32), [np.full(3, 100.5, f32) for _ in range(3)]
    used, mask, full = np.ones(3, np.uint8), np.zeros(3, np.uint8), np.zeros(3, np.uint8)
    alpha = f32(0.01)
    prune = f32(-alpha * f32(0.05))
    _one_mode_colour(image, weights, variance, *means, used, mask, full, _single_mode_steps(alpha, prune), prune,
                     f32(16.0), f32(9.0), f32(4.0), f32(75.0), True)
    assert full.tolist() == [0, 0, 1]
    assert weights[2] == f32(0.75) and variance[2] == f32(10.0) and means[0][2] == f32(100.5)
    assert weights[0] in (f32(1.0), BELOW_ONE) and means[0][0] < f32(100.5)
