"""Behaviour of every registered detector on small synthetic equirect clips.

Static scene -> no detections after warm-up; one moving box -> exactly one detection
whose box edges are within 2 px of the truth; a box crossing the ERP seam -> one
detection; identical outputs on identical input; clip A then clip B == clip B alone.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from omnibench import registry
from omnibench.camera.seam import Box, centre_in_box, wrapped_dx
from tests.detectors.detector_scenes import (
    BEHAVIOUR_PARAMS,
    BOX_W,
    WIDTH,
    equirect_info,
    run_detector,
    scene_frames,
)

FRAMES = 96
BOX_START = 70           # the box appears after 70 static frames
STATIC_FROM = 45         # warm-up allowed before this frame
TRACK_FROM = BOX_START + 8
TOLERANCE_PX = 2.0

DETECTORS = registry.detectors.names()
#: The built-in detectors, held to the 2-px box criterion. The optional motion-field
#: detectors of ``docs/reconstructions.md#detectors-of-the-related-papers`` ([S1]-[S3]) see the moving box only where their flow does,
#: and are held to a looser location test (test_moving_box_is_found_by_flow_detectors).
PAPER_AND_BASELINES = ["proposed", "con1", "con2", "con3", "mog2", "knn", "frame_difference",
                       "mog", "gmg", "cnt", "gsoc", "lsbp"]
FLOW_DETECTORS = [name for name in DETECTORS if name not in PAPER_AND_BASELINES]


@functools.cache
def _clip(name: str):
    """``(info, frames, truth)`` of the two test clips: ``box`` (mid-image) and ``seam``."""
    x0 = {"box": 100, "seam": 290}[name]
    frames, truth = scene_frames(FRAMES, boxes=[(BOX_START, x0, 60, 2)])
    return equirect_info(clip_id=name, n=FRAMES), frames, truth


@functools.cache
def _run(detector_name: str, clip_name: str):
    info, frames, _ = _clip(clip_name)
    return run_detector(_create(detector_name), info, frames)


def _create(detector_name: str):
    return registry.detectors.create(detector_name, BEHAVIOUR_PARAMS.get(detector_name, {}))


def _same(a, b) -> bool:
    return (len(a) == len(b) and all(
        x.frame_index == y.frame_index and x.detections == y.detections and np.array_equal(x.mask, y.mask)
        and x.image_size == y.image_size and x.periodic == y.periodic for x, y in zip(a, b, strict=True)))


def _edge_errors(box, truth) -> float:
    tx, ty, tw, th = truth
    dx_left = wrapped_dx(box.x, tx, WIDTH)
    return max(abs(dx_left), abs(dx_left + box.w - tw), abs(box.y - ty), abs(box.y + box.h - ty - th))


def test_every_required_detector_is_registered():
    assert set(PAPER_AND_BASELINES) <= set(DETECTORS)


@pytest.mark.parametrize("name", DETECTORS)
def test_one_output_per_frame_in_order(name):
    outputs = _run(name, "box")
    assert [o.frame_index for o in outputs] == list(range(FRAMES))
    assert all(o.image_size == (WIDTH, WIDTH // 2) and o.periodic for o in outputs)
    assert all(o.mask.dtype == np.uint8 and set(np.unique(o.mask)) <= {0, 255} for o in outputs)


@pytest.mark.parametrize("name", DETECTORS)
def test_static_scene_has_no_detections_after_warmup(name):
    outputs = _run(name, "box")
    noisy = [(o.frame_index, len(o.detections)) for o in outputs
             if STATIC_FROM <= o.frame_index < BOX_START and o.detections]
    assert noisy == []


@pytest.mark.parametrize("clip", ["box", "seam"])
@pytest.mark.parametrize("name", PAPER_AND_BASELINES)
def test_moving_box_is_one_detection_within_2px(name, clip):
    _, _, truth = _clip(clip)
    outputs = _run(name, clip)
    checked = 0
    for out in outputs:
        if out.frame_index < TRACK_FROM:
            continue
        (true_box,) = truth[out.frame_index]
        assert len(out.detections) == 1, f"frame {out.frame_index}: {out.detections}"
        det = out.detections[0]
        assert _edge_errors(det.box, true_box) <= TOLERANCE_PX, f"frame {out.frame_index}: {det.box} vs {true_box}"
        assert 0 <= det.box.x < WIDTH and 0 <= det.centre[0] < WIDTH
        checked += 1
    assert checked == FRAMES - TRACK_FROM


@pytest.mark.parametrize("clip", ["box", "seam"])
@pytest.mark.parametrize("name", FLOW_DETECTORS)
def test_moving_box_is_found_by_flow_detectors(name, clip):
    _, _, truth = _clip(clip)
    for out in _run(name, clip)[TRACK_FROM:]:
        (true_box,) = truth[out.frame_index]
        assert out.detections, f"frame {out.frame_index}: nothing found"
        for det in out.detections:   # every detection lies on the object (6 px margin)
            grown = Box(true_box[0] - 6, true_box[1] - 6, true_box[2] + 12, true_box[3] + 12)
            assert centre_in_box(det.centre, grown, WIDTH), f"frame {out.frame_index}: {det.box} vs {true_box}"


def test_seam_clip_really_crosses_the_seam():
    _, _, truth = _clip("seam")
    crossing = [t for t in range(TRACK_FROM, FRAMES) if truth[t][0][0] + BOX_W > WIDTH]
    assert len(crossing) >= 5 and truth[FRAMES - 1][0][0] < WIDTH // 2


@functools.cache
def _run_seam_then_box(detector_name: str):
    """A second, fresh instance fed the seam clip, then (after reset) the box clip."""
    detector = _create(detector_name)
    info_a, frames_a, _ = _clip("seam")
    info_b, frames_b, _ = _clip("box")
    return run_detector(detector, info_a, frames_a), run_detector(detector, info_b, frames_b)


@pytest.mark.parametrize("name", DETECTORS)
def test_two_runs_give_identical_outputs(name):
    first_clip, _ = _run_seam_then_box(name)
    assert _same(first_clip, _run(name, "seam"))


@pytest.mark.parametrize("name", DETECTORS)
def test_reset_clip_a_then_b_equals_b_alone(name):
    _, second_clip = _run_seam_then_box(name)
    assert _same(second_clip, _run(name, "box"))


#: [S1] edge tolerance: the background a box uncovers in one frame (its speed, 2 px)
#: is explained by the box's motion as well as by none, plus half the 5-px residual
#: window of the fine boundary (2 px): 4 px; one more for the rounding of the median vector.
S1_TOLERANCE_PX = 5.0


@pytest.mark.parametrize("clip", ["box", "seam"])
def test_s1_block_motion_box_is_one_detection_within_its_tolerance(clip):
    _, _, truth = _clip(clip)
    for out in _run("s1_block_motion", clip)[TRACK_FROM:]:
        (true_box,) = truth[out.frame_index]
        assert len(out.detections) == 1, f"frame {out.frame_index}: {out.detections}"
        assert _edge_errors(out.detections[0].box, true_box) <= S1_TOLERANCE_PX, f"frame {out.frame_index}"
