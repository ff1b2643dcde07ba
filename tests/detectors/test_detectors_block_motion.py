"""[S1] block motion detector: block matcher, boundary-block test, closed curves, dense field (``docs/reconstructions.md#s1-block-motion``)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from omnibench import registry
from omnibench.clips.formats.cdnet import read_cdnet
from omnibench.clips.model import ClipInfo
from omnibench.detectors.block_motion import PaddedFrame, block_motion, block_sums, dense_field, search_offsets
from omnibench.detectors.fine_boundary import fine_boundary
from omnibench.detectors.motion_boundary import (
    closed_regions,
    possible_boundary_blocks,
    verified_boundary_blocks,
)
from omnibench.errors import OmnibenchError
from omnibench.evaluation.pixel import PixelConfusion

B, S = 16, 7


def _texture(shape=(96, 160), seed=0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    coarse = rng.integers(0, 256, (shape[0] // 2, shape[1] // 2), dtype=np.uint8)
    return cv2.resize(coarse, shape[::-1], interpolation=cv2.INTER_LINEAR)


def _row_field(values, rows=5) -> np.ndarray:
    """Block field whose every row carries the horizontal motions ``values`` (dy = 0)."""
    field = np.zeros((rows, len(values), 2), np.float32)
    field[..., 0] = np.asarray(values, np.float32)
    return field


def test_search_offsets_cover_the_window_nearest_first():
    offsets = search_offsets(S)
    assert len(offsets) == (2 * S + 1) ** 2 == len({tuple(o) for o in offsets})
    assert tuple(offsets[0]) == (0, 0) and np.abs(offsets).max() == S
    lengths = (offsets ** 2).sum(axis=1)
    assert np.all(np.diff(lengths) >= 0)


def test_block_sums_are_exact():
    image = np.random.default_rng(1).integers(0, 256, (64, 96), dtype=np.uint8)
    expected = image.astype(np.int64).reshape(4, 16, 6, 16).sum(axis=(1, 3))
    assert np.array_equal(block_sums(image, 16), expected)
    assert block_sums(np.full((16, 16), 255, np.uint8), 16)[0, 0] == 255 * 256


@pytest.mark.parametrize(("dx", "dy"), [(0, 0), (3, 0), (0, -2), (-5, 4), (7, -7)])
def test_a_shifted_texture_gives_the_shift_at_every_interior_block(dx, dy):
    previous = _texture()
    current = np.roll(previous, (dy, dx), axis=(0, 1))     # G_t(x) = G_{t-1}(x - v)
    vectors = block_motion(previous, current, B, S)
    assert vectors.shape == (96 // B, 160 // B, 2)
    interior = vectors[1:-1, 1:-1]                        # blocks whose search window is inside the image
    assert np.all(interior[..., 0] == dx) and np.all(interior[..., 1] == dy)


def test_periodic_search_wraps_at_the_erp_seam():
    previous = _texture()
    current = np.roll(previous, -6, axis=1)
    vectors = block_motion(previous, current, B, S, periodic=True)
    assert np.all(vectors[1:-1, :, 0] == -6) and np.all(vectors[1:-1, :, 1] == 0)   # first and last column too


def test_zero_bias_keeps_flat_noisy_blocks_still():
    rng = np.random.default_rng(2)
    flat = np.full((64, 128), 120, np.float32)
    previous, current = (np.clip(flat + rng.normal(0, 2, flat.shape), 0, 255).astype(np.uint8) for _ in range(2))
    assert np.any(block_motion(previous, current, B, S) != 0)      # plain argmin follows the noise
    assert not np.any(block_motion(previous, current, B, S, zero_bias=1.0))


def test_block_motion_rejects_bad_frames():
    with pytest.raises(OmnibenchError):
        block_motion(np.zeros((32, 32), np.uint8), np.zeros((32, 48), np.uint8))
    with pytest.raises(OmnibenchError):
        block_motion(np.zeros((8, 8), np.uint8), np.zeros((8, 8), np.uint8), block=16)


def test_a_linear_field_has_no_possible_boundary():
    """[S1] Proposition 1: vectors that interpolate linearly mark nothing."""
    rows, cols = np.mgrid[0:6, 0:9].astype(np.float32)
    field = np.stack([0.5 * cols + 2, -0.25 * rows + 0.5 * cols], axis=2)
    assert not possible_boundary_blocks(field, epsilon=1.0, still_px=0.5).any()


def test_a_one_block_strip_is_verified_at_its_centre():
    field = _row_field([0, 0, 0, 0, 3, 0, 0, 0, 0])
    possible = possible_boundary_blocks(field, 1.0, 0.5)
    assert np.array_equal(np.flatnonzero(possible[2]), [3, 4, 5])     # ||2v2 - v1 - v3|| = 3, 6, 3
    for rule in ("as_written", "symmetric"):
        boundary = verified_boundary_blocks(possible, rule)
        assert np.array_equal(np.flatnonzero(boundary[2]), [4]) and boundary[:, 4].sum() == 5


def test_a_step_edge_gives_runs_of_two_that_the_written_verification_rejects():
    field = _row_field([0, 0, 0, 0, 4, 4, 4, 4, 4, 4, 4, 0, 0, 0, 0])
    possible = possible_boundary_blocks(field, 1.0, 0.5)
    assert np.array_equal(np.flatnonzero(possible[2]), [3, 4, 10, 11])
    assert not verified_boundary_blocks(possible, "as_written").any()
    assert not verified_boundary_blocks(possible, "symmetric").any()
    assert np.array_equal(verified_boundary_blocks(possible, "none"), possible)


def test_epsilon_tolerates_small_second_differences():
    field = _row_field([0, 0, 0, 0.8, 0, 0, 0])                        # second differences -0.8, 1.6, -0.8
    assert np.array_equal(np.flatnonzero(possible_boundary_blocks(field, epsilon=1.0)[2]), [3])
    assert np.array_equal(np.flatnonzero(possible_boundary_blocks(field, epsilon=0.5)[2]), [2, 3, 4])
    assert not possible_boundary_blocks(field, epsilon=2.0).any()


def test_zero_motion_suppression():
    field = _row_field([0, 0, 0.4, -0.4, 0.4, 0, 0])                   # second difference 1.6 at column 3
    assert not possible_boundary_blocks(field, 1.0, still_px=0.5).any()
    assert possible_boundary_blocks(field, 1.0, still_px=0.0)[2, 3]


def test_written_rule_is_asymmetric_and_symmetric_variant_is_not():
    possible = np.zeros((1, 9), bool)
    possible[0, [2, 3, 4, 6]] = True                                   # P1 P2 not, P3..P5, P6 not, P7 possible
    assert np.array_equal(np.flatnonzero(verified_boundary_blocks(possible, "as_written")), [3])
    assert not verified_boundary_blocks(possible, "symmetric").any()
    mirrored = possible[:, ::-1]
    assert not verified_boundary_blocks(mirrored, "as_written").any()   # one clear point on its left only


def test_unknown_verification_rule_is_an_error():
    with pytest.raises(OmnibenchError):
        verified_boundary_blocks(np.zeros((3, 9), bool), "majority")


def test_edges_are_tested_only_where_the_critical_points_exist_or_wrap():
    field = _row_field([3, 0, 0, 0, 0, 0, 0, 0])
    assert not possible_boundary_blocks(field, 1.0)[2, 0]              # no left neighbour
    wrapped = possible_boundary_blocks(field, 1.0, periodic=True)
    assert np.array_equal(np.flatnonzero(wrapped[2]), [0, 1, 7])
    assert np.array_equal(np.flatnonzero(verified_boundary_blocks(wrapped, "as_written", periodic=True)[2]), [0])


def test_closed_regions_fill_a_ring_also_across_the_seam():
    ring = np.zeros((8, 12), bool)
    ring[2:6, 3:8] = True
    ring[3:5, 4:7] = False
    filled = closed_regions(ring)
    assert np.array_equal(filled > 0, np.pad(np.ones((4, 5), bool), ((2, 2), (3, 4))))
    rolled = np.roll(ring, 7, axis=1)                                  # the ring now spans the seam
    assert np.array_equal(closed_regions(rolled, periodic=True), np.roll(filled, 7, axis=1))
    assert closed_regions(rolled, periodic=False).sum() < filled.sum()


def test_dense_field_interpolates_between_block_centres():
    """Block ``i`` of side 4 has its vector at pixel ``4 i + 1.5``; linear between, constant beyond."""
    grid = np.zeros((2, 3, 2), np.float32)
    grid[:, :, 0] = [0, 4, 8]
    grid[:, :, 1] = [[0, 0, 0], [2, 2, 2]]
    field = dense_field(grid, 4, (12, 8))
    assert field.shape == (8, 12, 2)
    assert np.allclose(field[3, :, 0], [0, 0, 0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5, 8, 8])
    assert np.allclose(field[:, 7, 1], [0, 0, 0.25, 0.75, 1.25, 1.75, 2, 2])
    wrapped = dense_field(grid, 4, (12, 8), periodic=True)     # from 8 at pixel 9.5 to 0 at 13.5 = 1.5 + W
    assert np.allclose(wrapped[3, :, 0], [3, 1, 0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5, 7, 5])
    assert np.allclose(dense_field(grid, 4, (14, 9))[8, 12:, 1], 2)   # pixels past the last block: nearest


def _textured_object_clip(verification: str, fine: str):
    """A randomly textured 96x64 object moving 3 px/frame over a textured background."""
    rng = np.random.default_rng(3)
    width, height = 320, 160
    background = cv2.resize(rng.integers(0, 256, (height // 4, width // 4), dtype=np.uint8), (width, height),
                            interpolation=cv2.INTER_CUBIC)
    obj = rng.integers(0, 256, (64, 96), dtype=np.uint8)
    frames, truth = [], []
    for t in range(12):
        frame = background.copy()
        x = 100 + 3 * t
        frame[40:104, x:x + 96] = obj
        frame = np.clip(frame + rng.normal(0, 2, frame.shape), 0, 255).astype(np.uint8)
        frames.append(cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR))
        truth.append((x, 40, 96, 64))
    info = ClipInfo(clip_id="s1", fps=10.0, frame_size=(width, height), num_frames=12, projection="equirect")
    detector = registry.detectors.create("s1_block_motion",
                                         {"verification": verification, "fine_boundary": fine, "gamma": 1.0})
    detector.reset(info)
    return [detector.process(frame, i) for i, frame in enumerate(frames)], truth


@pytest.mark.parametrize("fine", ["blocks", "dense"])
def test_a_textured_object_is_found_within_a_few_pixels(fine):
    """Without verification the filled curve is the object's blocks plus a ring; rim refined to pixels.

    Tolerance 5 px: the background uncovered in one frame (3 px, the speed) is explained
    by the object's motion as well as by none, plus half the 5-px residual window. The
    block refinement gives exactly one detection; the dense field, whose vectors blend
    the two motions at the uncovered edge, may add small blobs there (inside the object's box).
    """
    outputs, truth = _textured_object_clip("none", fine)
    assert outputs[0].detections == ()
    for out in outputs[1:]:
        x, y, w, h = truth[out.frame_index]
        if fine == "blocks":
            assert len(out.detections) == 1
        largest = max(out.detections, key=lambda d: d.area)
        errors = (largest.box.x - x, largest.box.y - y, largest.box.x + largest.box.w - x - w,
                  largest.box.y + largest.box.h - y - h)
        assert max(map(abs, errors)) <= 5, (out.frame_index, largest.box, truth[out.frame_index])
        for det in out.detections:
            assert x - 5 <= det.box.x and det.box.x + det.box.w <= x + w + 5
            assert y - 5 <= det.box.y and det.box.y + det.box.h <= y + h + 5


def test_a_closed_curve_without_motion_is_dropped():
    current = _texture((64, 96))
    vectors = np.zeros((4, 6, 2), np.int32)
    ring = np.zeros((4, 6), np.uint8)
    ring[1:3, 1:4] = 255
    padded = PaddedFrame.of(current, S, False)
    for mode in ("dense", "blocks", "none"):
        assert not fine_boundary(ring, ring > 0, vectors, padded, current, B, mode).any()
    vectors[1:3, 1:4] = (2, 0)
    assert fine_boundary(ring, ring > 0, vectors, padded, current, B, "none").sum() == 255 * 2 * 3 * B * B


def _highway_f_measure(data_root, params: dict):
    clip = read_cdnet(data_root / "cdnet_highway")
    start, stop = clip.info.evaluated_frames or (469, 1700)
    detector = registry.detectors.create("s1_block_motion", params)
    detector.reset(clip.info)
    confusion = PixelConfusion()
    for i, frame in enumerate(clip.frames()):
        out = detector.process(frame, i)
        if start <= i < stop:
            confusion.add(out.mask, clip.label_mask(i), clip.roi, where=f"{clip.info.source} frame {i}")
    return confusion.metrics()


@pytest.mark.slow
@pytest.mark.data
def test_cdnet_highway_pixel_f_measure_of_s1(data_root):
    """Real video: S1 without verification segments the cars; the written rule keeps few, correct, blocks."""
    results = {label: _highway_f_measure(data_root, params) for label, params in
               [("as_written", {}), ("none", {"verification": "none"})]}
    for label, m in results.items():
        print(f"\nCDnet highway s1_block_motion verification={label}: F-measure {m.f_measure:.4f} "
              f"precision {m.precision:.4f} recall {m.recall:.4f}")
    assert results["none"].f_measure > 0.65 and results["none"].precision > 0.7
    assert results["as_written"].precision > 0.6 and results["as_written"].recall < results["none"].recall / 5


@pytest.mark.parametrize("projection", ["equirect", "perspective"])
def test_frames_that_are_not_whole_blocks_give_full_size_masks(projection):
    """338 x 170: the last 2 columns and 10 rows are outside every block; the ERP grid does not wrap."""
    previous = cv2.cvtColor(_texture((170, 338)), cv2.COLOR_GRAY2BGR)
    current = previous.copy()
    current[40:104, 150:246] = np.roll(previous[40:104, 150:246], 3, axis=1)
    info = ClipInfo(clip_id="odd", fps=10.0, frame_size=(338, 170), num_frames=2, projection=projection)
    detector = registry.detectors.create("s1_block_motion", {"verification": "none"})
    detector.reset(info)
    outputs = [detector.process(frame, i) for i, frame in enumerate([previous, current])]
    assert all(o.mask.shape == (170, 338) for o in outputs)
    assert outputs[0].detections == () and len(outputs[1].detections) >= 1
    assert not outputs[1].mask[:, 320:].any() and not outputs[1].mask[160:].any()


@pytest.mark.parametrize("verification", ["as_written", "symmetric"])
def test_the_written_rules_find_a_one_block_wide_bar(verification):
    """A textured 16 x 80 bar in one block column, moving 2 px/frame along itself.

    Along the rows its column is a one-block strip (runs of three possible blocks), so
    both written rules verify it and the closed curve is the bar's own blocks. Edges
    within 5 px (speed 2 + half the residual window 2 + 1), x exactly.
    """
    rng = np.random.default_rng(4)
    width, height = 320, 160
    background = cv2.resize(rng.integers(0, 256, (height // 4, width // 4), dtype=np.uint8), (width, height),
                            interpolation=cv2.INTER_CUBIC)
    bar = rng.integers(0, 256, (80, 16), dtype=np.uint8)
    info = ClipInfo(clip_id="bar", fps=10.0, frame_size=(width, height), num_frames=10, projection="perspective")
    detector = registry.detectors.create("s1_block_motion", {"verification": verification})
    detector.reset(info)
    for t in range(10):
        frame = background.copy()
        frame[30 + 2 * t:110 + 2 * t, 160:176] = bar
        frame = np.clip(frame + rng.normal(0, 2, frame.shape), 0, 255).astype(np.uint8)
        out = detector.process(cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR), t)
        if t == 0:
            assert out.detections == ()
            continue
        (det,) = out.detections
        assert (det.box.x, det.box.w) == (160, 16)
        assert abs(det.box.y - (30 + 2 * t)) <= 5 and abs(det.box.y + det.box.h - (110 + 2 * t)) <= 5
