"""Foreground models: OpenCV defaults (``docs/gmm.md``), our Stauffer–Grimson, Con2's look-ahead, Con3's ghost."""

from __future__ import annotations

import numpy as np
import pytest

from omnibench import registry
from omnibench.detectors.sg1999 import StaufferGrimsonModel
from omnibench.detectors.zivkovic import ZivkovicGMM
from omnibench.errors import OmnibenchError
from tests.detectors.detector_scenes import (
    background_image,
    equirect_info,
    run_detector,
    scene_frames,
)


def _model(name: str, **params):
    detector = registry.detectors.create(name, params)
    detector.reset(equirect_info())
    return detector._model if hasattr(detector, "_model") else detector._subtractor


def test_proposed_zivkovic_is_mog2_with_the_spec_defaults():
    mog2 = _model("proposed", gmm="zivkovic")
    assert (mog2.getHistory(), mog2.getVarThreshold(), mog2.getNMixtures()) == (500, 16.0, 5)
    assert mog2.getBackgroundRatio() == pytest.approx(0.9)
    assert mog2.getDetectShadows() is False


def test_proposed_default_is_the_compiled_zivkovic_gmm_with_the_same_defaults():
    model = _model("proposed")
    assert isinstance(model, ZivkovicGMM)
    assert (model.history, model.var_threshold, model.n_mixtures, model.background_ratio) == (500, 16.0, 5, 0.9)
    assert model.detect_shadows is False and model.shadow_threshold == 0.5


def test_both_readings_of_th_reach_mog2():
    mog2 = _model("proposed", gmm="zivkovic", var_threshold=25.0, background_ratio=0.7, n_mixtures=3)
    assert mog2.getVarThreshold() == 25.0 and mog2.getBackgroundRatio() == pytest.approx(0.7)
    assert mog2.getNMixtures() == 3
    fast = _model("proposed", var_threshold=25.0, background_ratio=0.7, n_mixtures=3)
    assert (fast.var_threshold, fast.background_ratio, fast.n_mixtures) == (25.0, 0.7, 3)


def test_kb2001_is_bgsegm_mog_with_its_defaults():
    mog = _model("proposed", gmm="kb2001")
    assert (mog.getHistory(), mog.getNMixtures()) == (200, 5)
    assert mog.getBackgroundRatio() == pytest.approx(0.7) and mog.getNoiseSigma() == 15.0


def test_impossible_variant_settings_are_errors():
    with pytest.raises(OmnibenchError, match="var_threshold"):
        registry.detectors.create("proposed", {"gmm": "kb2001", "var_threshold": 16.0})
    with pytest.raises(OmnibenchError, match="detect_shadows"):
        registry.detectors.create("proposed", {"gmm": "sg1999", "detect_shadows": True})
    with pytest.raises(OmnibenchError, match="gamma"):
        registry.detectors.create("proposed", {"gamma": 0})
    with pytest.raises(OmnibenchError, match="did you mean 'gamma'"):
        registry.detectors.create("mog2", {"gama": 1.0})


def test_every_detector_documents_its_parameters_and_reconstructions_say_so():
    for info in registry.detectors.infos():
        assert info.summary and info.display_name != info.name
        missing = [p.name for p in info.params if not p.doc]
        assert missing == [], f"{info.name}: undocumented {missing}"
        assert {"gamma", "processing_width", "min_contour_length"} <= {p.name for p in info.params}
    for name in ("con1", "con2", "con3"):
        assert "reconstructed" in registry.detectors.get(name).display_name


def test_mog2_baseline_drops_shadows_that_proposed_keeps():
    bg = background_image()
    frames = [bg] * 60
    shadowed = bg.copy()
    shadowed[50:90, 100:160] = (bg[50:90, 100:160] * 0.7).astype(np.uint8)
    frames = frames + [shadowed] * 3
    info = equirect_info(n=len(frames))
    with_shadows = run_detector(registry.detectors.create("mog2", {"gamma": 1.0}), info, frames)[-1]
    without = run_detector(registry.detectors.create("proposed", {"gamma": 1.0}), info, frames)[-1]
    assert with_shadows.detections == ()
    (det,) = without.detections
    assert (det.box.x, det.box.y, det.box.w, det.box.h) == (100, 50, 60, 40)


class TestStaufferGrimson:
    def test_constant_scene_is_background_and_weights_stay_normalised(self):
        model = StaufferGrimsonModel(n_mixtures=3)
        image = background_image()
        for _ in range(20):
            assert not model.apply(image).any()
        assert np.allclose(model.weight.sum(axis=0), 1.0, atol=1e-5)

    def test_new_value_is_foreground_until_it_becomes_background(self):
        model = StaufferGrimsonModel(n_mixtures=3, history=20, background_ratio=0.7)
        dark, bright = np.full((4, 4), 50, np.uint8), np.full((4, 4), 200, np.uint8)
        for _ in range(40):
            model.apply(dark)
        assert model.apply(bright).all()               # no component matches 200
        assert not model.apply(dark).any()             # the old background still wins
        masks = [model.apply(bright) for _ in range(40)]
        assert masks[0].all() and not masks[-1].any()  # the new value took over the weight

    def test_match_threshold_is_in_units_of_the_variance(self):
        model = StaufferGrimsonModel(n_mixtures=2, var_threshold=6.25, learning_rate=0.0)
        base = np.full((1, 2), 100, np.uint8)
        model.apply(base)
        var = model.var[0, 0, 0]
        near = int(np.floor(np.sqrt(6.25 * var))) - 1
        far = int(np.ceil(np.sqrt(6.25 * var))) + 1
        assert model.apply(np.array([[100 + near, 100 + far]], np.uint8)).tolist() == [[0, 255]]


def test_con2_reports_each_frame_one_frame_late():
    frames, _ = scene_frames(30, boxes=[(5, 100, 60, 2)])
    detector = registry.detectors.create("con2", {"init_frames": 5})
    detector.reset(equirect_info(n=30))
    assert detector.latency == 1
    assert detector.process(frames[0], 0) is None
    indices = [detector.process(f, i).frame_index for i, f in enumerate(frames[1:], start=1)]
    assert indices == list(range(29))
    (last,) = detector.flush()
    assert last.frame_index == 29 and detector.flush() == []


def test_con2_three_frame_difference_is_attributed_to_the_middle_frame():
    frames, truth = scene_frames(30, boxes=[(0, 100, 60, 2)])
    outputs = run_detector(registry.detectors.create("con2", {"init_frames": 30}), equirect_info(n=30), frames)
    # without a background yet, the mask is the three-frame AND: the object at t only
    det = outputs[20].detections[0]
    x, y, w, h = truth[20][0]
    assert abs(det.box.x - x) <= 2 and abs(det.box.x + det.box.w - x - w) <= 2


def test_con3_default_group_background_leaves_a_trailing_ghost():
    speed, group = 2, 8
    frames, truth = scene_frames(60, boxes=[(20, 100, 60, speed)])
    outputs = run_detector(registry.detectors.create("con3"), equirect_info(n=60), frames)
    for out in outputs[40:]:
        (det,) = out.detections
        x, y, w, h = truth[out.frame_index][0]
        assert abs(det.box.x + det.box.w - x - w) <= 2          # leading edge exact
        assert 2 < x - det.box.x <= group * speed               # trailing ghost within the group's memory
        assert abs(det.box.y - y) <= 2 and abs(det.box.h - h) <= 2


def test_con3_groups_blobs_whose_grown_boxes_overlap():
    bg = background_image()
    frames = [bg] * 10
    two = bg.copy()
    two[40:60, 100:110] = 255
    two[40:60, 114:124] = 255       # 4 px gap: merged with g = 3 (boxes grown 3 px each side)
    frames.append(two)
    info = equirect_info(n=len(frames))
    grouped = run_detector(registry.detectors.create("con3", {"gamma": 1.0}), info, frames)[-1]
    apart = run_detector(registry.detectors.create("con3", {"gamma": 1.0, "group_gap": None}), info, frames)[-1]
    assert [(d.box.x, d.box.w) for d in grouped.detections] == [(100, 24)]
    assert len(apart.detections) == 2


@pytest.mark.parametrize("model", ["mean", "running"])
@pytest.mark.parametrize("grayscale", [False, True])
def test_con3_background_models_find_the_box_leading_edge(model, grayscale):
    frames, truth = scene_frames(40, boxes=[(20, 100, 60, 2)])
    outputs = run_detector(registry.detectors.create("con3", {"model": model, "grayscale": grayscale}),
                           equirect_info(n=40), frames)
    x, y, w, h = truth[39][0]
    right_edges = [d.box.x + d.box.w for d in outputs[39].detections]
    assert any(abs(edge - (x + w)) <= 2 for edge in right_edges)


@pytest.mark.parametrize("grayscale", [False, True])
def test_con3_minmax_flags_only_values_outside_the_group_range(grayscale):
    frames, truth = scene_frames(30, boxes=[(20, 100, 60, 2)])
    detector = registry.detectors.create("con3", {"model": "minmax", "gamma": 1.0, "grayscale": grayscale})
    detector.reset(equirect_info(n=30))
    for i, frame in enumerate(frames):
        image, _ = detector.front.prepare(frame, i)
        mask, _ = detector.foreground(image, i)
    x, y, w, h = truth[29][0]
    assert mask[y:y + h, x + w - 2:x + w].all()       # the 2 px the box just entered
    assert not mask[:, :x - 20].any()                  # the static background
    # inside the box both stripe colours are in the 8-frame group: not foreground
    assert not mask[y + 2:y + h - 2, x + 4:x + w - 6].any()
