"""The registered metric families (the registry of metrics) and the FP-rate interval over blocks of frames."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from omnibench import registry
from omnibench.camera.seam import Box
from omnibench.cli import main
from omnibench.clips.model import GroundTruthObject
from omnibench.config import EvaluationSettings, validate_mapping
from omnibench.evaluation.api import combine, evaluate_job
from omnibench.evaluation.families.false_positives import fp_interval
from omnibench.evaluation.families.tracking import IDENTITY_KEYS
from omnibench.evaluation.family import build, family_classes
from omnibench.evaluation.notes import TRACKING_ALL_CLASSES
from omnibench.evaluation.results import RunEvaluation

SETTINGS = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=500)


def _run(toy, settings=SETTINGS, tracker: str | None = "kf"):
    clip, rec = toy
    job = evaluate_job(clip, rec.detection_table(), rec.track_table() if tracker else None, rec.timing_table(),
                       image_size=(1000, 500), periodic=False, settings=settings, pixel=None, detector_label="det",
                       tracker_label=tracker)
    return combine([job], settings)


def test_every_family_module_registers_its_family():
    modules = {info.cls.__module__.rsplit(".", 1)[1] for info in registry.metrics.infos()}
    assert modules == {"detection_rate", "motion", "false_positives", "lighting", "localisation", "cdnet_pixel",
                       "tracking", "timing"}
    assert [c.section for c in family_classes()] == ["detection_rate", "motion_detection_rate", "false_positives",
                                                      "lighting", "localisation", "pixel", "tracking", "timing"]


def test_list_metrics_shows_every_family_with_its_parameters(capsys):
    main(["list", "metrics"])
    out = capsys.readouterr().out
    lines = out.splitlines()
    for info in registry.metrics.infos():
        assert any(line.startswith(info.name) for line in lines), info.name
        assert info.summary and info.summary in out.replace("\n  ", " "), info.name
        assert "docs/metrics.md" in info.summary, info.name
        for p in info.params:
            assert any(line.startswith(p.name + " ") and repr(p.default)[:20] in line for line in lines), (info.name,
                                                                                                          p.name)
    params = {info.name: {p.name for p in info.params} for info in registry.metrics.infos()}
    assert params["detection_rate"] == {"distance_bins_m", "classes", "object_fraction", "group_rule", "bootstrap",
                                        "confidence", "seed"}
    assert params["false_positives"] == {"bootstrap", "confidence", "seed"}
    assert params["timing"] == {"timing_warmup_frames"}
    assert params["cdnet_pixel"] == set()


def test_family_parameters_are_the_evaluation_settings_with_their_defaults():
    defaults = EvaluationSettings()
    for info in registry.metrics.infos():
        for p in info.params:
            assert p.name in EvaluationSettings.model_fields, (info.name, p.name)
            assert p.default == getattr(defaults, p.name), (info.name, p.name)
            assert p.doc, (info.name, p.name)
            # one declaration: the settings field is the family's own field
            assert EvaluationSettings.model_fields[p.name].annotation == info.model.model_fields[p.name].annotation


def test_family_is_built_from_the_settings_through_the_registry():
    settings = SETTINGS.model_copy(update={"seed": 7, "bootstrap": 33, "classes": ["vehicle"], "matching": "iou"})
    built = {f.section: f for f in build(settings)}
    assert built["false_positives"].params.seed == 7
    assert built["detection_rate"].params.bootstrap == 33
    assert built["localisation"].params.classes == ["vehicle"]
    assert built["tracking"].iou_distances


def test_bad_family_parameter_is_one_clear_error():
    from omnibench.errors import OmnibenchError

    with pytest.raises(OmnibenchError, match="confidence"):
        registry.metrics.create("false_positives", {"confidence": 1.5})
    with pytest.raises(OmnibenchError, match="distance_bins_m"):
        registry.metrics.create("detection_rate", {"distance_bins_m": [5.0, 0.0]})
    with pytest.raises(OmnibenchError, match="evaluation.distance_bins_m"):
        validate_mapping({"clips": [{"synthetic": "sunny"}], "detectors": [{"name": "mog2"}],
                          "evaluation": {"distance_bins_m": [5.0, 0.0]}}, source="cfg.yaml", base_dir=".")


@pytest.mark.parametrize("name", ["localisation", "false_positives", "tracking", "detection_rate"])
def test_combine_goes_through_the_registered_family(toy, monkeypatch, name):
    cls = registry.metrics.get(name).cls

    def replaced(self, jobs):
        raise RuntimeError(f"{name} family called")

    monkeypatch.setattr(cls, "combine", replaced)
    with pytest.raises(RuntimeError, match=f"{name} family called"):
        _run(toy)


def test_tracking_section_holds_paper_clear_identity_and_hota(toy):
    run = _run(toy)
    t = run.methods["det+kf"].tracking
    assert set(IDENTITY_KEYS) <= set(t.clear)
    assert {"mota", "motp", "motp_unit", "idsw", "frag", "mt"} <= set(t.clear)
    assert t.clear["idf1"] == pytest.approx(48 / 58)
    assert t.clear["mota"] == pytest.approx(1 - 5 / 30)
    assert set(t.hota) == {"hota", "deta", "assa", "detre", "detpr", "assre", "asspr", "loca"}
    assert _run(toy, tracker=None).methods["det"].tracking is None


def test_per_class_tracking_note_is_in_metrics_json(toy, tmp_path):
    run = _run(toy)
    path = run.save(tmp_path / "metrics.json")
    loaded = RunEvaluation.load(path)
    assert TRACKING_ALL_CLASSES in loaded.methods["det+kf"].notes
    assert "tracks carry no class" in path.read_text()
    assert TRACKING_ALL_CLASSES not in _run(toy, tracker=None).methods["det"].notes


def test_fp_interval_on_the_toy_is_seeded_and_brackets_the_rate(toy):
    # the toy's 10 frames at 10 fps are one block of 1 s: one unit, no interval
    fp = _run(toy).methods["det+kf"].false_positives
    assert fp.fp_rate == pytest.approx(1 / 28)
    assert (fp.fp_rate_units, fp.fp_rate_clusters, fp.fp_rate_interval) == (1, 1, "none")
    assert math.isnan(fp.fp_rate_low) and math.isnan(fp.fp_rate_high)
    # at 1 fps every frame is a block: one of the 10 holds the only false positive, 0.9 ** 10 = 35 % of
    # resamples miss it; one clip, so the interval is over its blocks and says so
    clip, rec = toy
    slow = (dataclasses.replace(clip, info=dataclasses.replace(clip.info, fps=1.0)), rec)
    fp = _run(slow).methods["det+kf"].false_positives
    assert (fp.fp_rate_units, fp.fp_rate_clusters, fp.fp_rate_interval) == (10, 1, "units")
    assert fp.fp_rate_low == 0.0
    assert 1 / 28 < fp.fp_rate_high < 1.0
    again = _run(slow).methods["det+kf"].false_positives
    assert (again.fp_rate_low, again.fp_rate_high) == (fp.fp_rate_low, fp.fp_rate_high)
    other = _run(slow, SETTINGS.model_copy(update={"seed": 3})).methods["det+kf"].false_positives
    assert other.fp_rate_high != fp.fp_rate_high
    none = _run(slow, SETTINGS.model_copy(update={"bootstrap": 0})).methods["det+kf"].false_positives
    assert math.isnan(none.fp_rate_low) and math.isnan(none.fp_rate_high)
    assert none.fp_rate_interval == "none"


def fp_clip(build, per_frame_fp: list[int], objects: int, seed: int = 0, clip_id: str = "fp", fps: float = 1.0):
    """``objects`` ground-truth boxes in every frame; frame ``f`` has ``per_frame_fp[f]`` of its
    ``objects`` detection slots replaced by a false positive in an empty row (the rest are TP).

    At the default 1 fps every frame is a block of 1 s (a unit of the FP-rate interval)."""
    boxes = [Box(30.0 * k, 20.0, 20, 40) for k in range(objects)]
    frames = len(per_frame_fp)
    gt = {f: [GroundTruthObject(k + 1, "pedestrian", b, distance_m=7.0) for k, b in enumerate(boxes)]
          for f in range(frames)}
    clip = build.make_clip(gt, num_frames=frames, size=(1000, 500), clip_id=clip_id, fps=fps)
    rng = np.random.default_rng(seed)
    dets = {}
    for f, n_fp in enumerate(per_frame_fp):
        false = set(rng.choice(objects, size=n_fp, replace=False).tolist())
        dets[f] = [Box(30.0 * k, 300.0, 20, 40) if k in false else b for k, b in enumerate(boxes)]
    return clip, build.record(dets, (1000, 500))


def _fp_summary(build, per_frame_fp, objects, settings, seed=0, fps=1.0):
    clip, rec = fp_clip(build, per_frame_fp, objects, seed, fps=fps)
    job = evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500),
                       periodic=False, settings=settings, pixel=None, detector_label="d")
    return combine([job], settings).methods["d"].false_positives


def test_fp_interval_resamples_frames_not_detections(build):
    # frames 0-2: five false positives each, frames 3-5: five true positives each (1 fps: a block is a
    # frame). Resampling the six blocks gives k/6 with k ~ Binomial(6, 1/2): P(k <= 0) = 1/64 < 2.5 % <
    # P(k <= 1) = 7/64, so the interval is [1/6, 5/6]; resampling the 30 detections as independent would
    # give about 0.5 +- 0.18.
    fp = _fp_summary(build, [5, 5, 5, 0, 0, 0], 5, SETTINGS.model_copy(update={"bootstrap": 4000}))
    assert (fp.tp, fp.fp, fp.fp_rate, fp.fp_rate_units) == (15, 15, 0.5, 6)
    assert (fp.fp_rate_low, fp.fp_rate_high) == pytest.approx((1 / 6, 5 / 6))
    assert (fp.fp_rate_clusters, fp.fp_rate_interval) == (1, "units")


def test_fp_interval_resamples_blocks_of_1_s_not_frames(build):
    # the same at 2 fps with every frame doubled: 6 blocks of 2 frames, the same interval [1/6, 5/6].
    # Resampling the 12 frames would give k/12, P(k <= 2) = 79/4096 < 2.5 % < P(k <= 3) = 299/4096:
    # [1/4, 3/4].
    fp = _fp_summary(build, [5] * 6 + [0] * 6, 5, SETTINGS.model_copy(update={"bootstrap": 4000}), fps=2.0)
    assert (fp.tp, fp.fp, fp.fp_rate, fp.fp_rate_units) == (30, 30, 0.5, 6)
    assert (fp.fp_rate_low, fp.fp_rate_high) == pytest.approx((1 / 6, 5 / 6))


@pytest.mark.parametrize("frames", [1, 2, 4])
def test_fp_interval_is_undefined_below_the_minimum_of_frames(build, frames):
    fp = _fp_summary(build, [5, 0, 5, 0][:frames], 5, SETTINGS.model_copy(update={"bootstrap": 500}))
    assert fp.fp_rate_units == frames and math.isfinite(fp.fp_rate)
    assert math.isnan(fp.fp_rate_low) and math.isnan(fp.fp_rate_high)
    assert fp.fp_rate_interval == fp.fp_rate_one_to_one_interval == "none"
    assert all(map(math.isnan, fp_interval(fp)))  # no Wilson fallback: the file records its units


def test_fp_interval_is_undefined_below_the_minimum_of_blocks(build):
    # 40 frames with detections at 10 fps are 4 blocks of 1 s: fewer than MIN_UNITS, no interval
    fp = _fp_summary(build, [2, 0, 1, 3] * 10, 5, SETTINGS.model_copy(update={"bootstrap": 500}), fps=10.0)
    assert fp.fp_rate_units == 4 and fp.frames == 40
    assert math.isnan(fp.fp_rate_low) and fp.fp_rate_interval == "none"
    fp = _fp_summary(build, [2, 0, 1, 3] * 13, 5, SETTINGS.model_copy(update={"bootstrap": 500}), fps=10.0)
    assert fp.fp_rate_units == 6 and fp.fp_rate_interval == "units"
    assert fp.fp_rate_low < fp.fp_rate < fp.fp_rate_high


def test_fp_interval_resamples_clips_with_enough_of_them(build, tmp_path):
    # 6 exhaustive clips of 10 s at 1 fps whose FP rates differ (0.1 ... 0.6, each frame 10 detections):
    # the clustered interval carries that spread, each clip alone has its within-clip interval
    settings = SETTINGS.model_copy(update={"bootstrap": 1000})
    jobs = []
    for k in range(6):
        per_frame = [k + 1] * 10
        clip, rec = fp_clip(build, per_frame, 10, seed=k, clip_id=f"clip{k}")
        jobs.append(evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500),
                                 periodic=False, settings=settings, pixel=None, detector_label="d"))
    run = combine(jobs, settings)
    fp = run.methods["d"].false_positives
    assert fp.fp_rate == pytest.approx(0.35)
    assert (fp.fp_rate_units, fp.fp_rate_clusters, fp.fp_rate_interval) == (60, 6, "clustered")
    # standard error of the mean of 6 clip rates (sd 0.187) is 0.076; t(5) makes the 95 % arm about 0.2
    assert fp.fp_rate_high - fp.fp_rate_low > 0.25
    for k in range(6):
        alone = run.by_clip[f"clip{k}"]["d"].false_positives
        assert (alone.fp_rate_clusters, alone.fp_rate_interval) == (1, "units")
        # every frame of a clip has the same ratio: no spread, each block one trial (Wilson, n = 10)
        assert alone.fp_rate_low < alone.fp_rate < alone.fp_rate_high
    loaded = RunEvaluation.load(run.save(tmp_path / "metrics.json"))
    assert loaded.methods["d"].false_positives == fp


def test_fp_interval_round_trips_and_old_files_load(build, tmp_path):
    settings = SETTINGS.model_copy(update={"bootstrap": 300})
    clip, rec = fp_clip(build, [1, 0, 2, 0, 0, 3], 4)
    job = evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500),
                       periodic=False, settings=settings, pixel=None, detector_label="d")
    run = combine([job], settings)
    fp = run.methods["d"].false_positives
    assert fp.fp == 6 and fp.tp == 18 and fp.fp_rate_low < 0.25 < fp.fp_rate_high
    loaded = RunEvaluation.load(run.save(tmp_path / "metrics.json"))
    assert loaded.methods["d"].false_positives == fp
    assert loaded.methods["d"].false_positives.fp_rate_interval == "units"
    old = run.to_json()
    for key in ("fp_rate_clusters", "fp_rate_interval", "fp_rate_one_to_one_interval"):
        del old["methods"]["d"]["false_positives"][key]
    before_kinds = RunEvaluation.from_json(old).methods["d"].false_positives
    assert (before_kinds.fp_rate_clusters, before_kinds.fp_rate_interval) == (0, "units")  # their intervals were over units
    assert (before_kinds.fp_rate_low, before_kinds.fp_rate_high) == (fp.fp_rate_low, fp.fp_rate_high)
    for key in ("fp_rate_low", "fp_rate_high"):
        del old["methods"]["d"]["false_positives"][key]
    legacy = RunEvaluation.from_json(old).methods["d"].false_positives
    assert math.isnan(legacy.fp_rate_low) and math.isnan(legacy.fp_rate_high)
    assert legacy.fp_rate_interval == "none"
    assert legacy.fp_rate == fp.fp_rate


@pytest.mark.slow
def test_fp_interval_covers_a_known_fp_probability_in_at_least_90_of_100_trials(build):
    # Each of 8 detections per frame is false with probability q_f, and q_f itself varies from frame
    # to frame (Beta(2, 6), mean 0.25): detections of a frame are correlated, the truth is E[q_f] = 0.25.
    settings = EvaluationSettings(warmup_frames=0, timing_warmup_frames=0, bootstrap=1000)
    truth, objects, frames = 0.25, 8, 40
    covered = 0
    for trial in range(100):
        rng = np.random.default_rng(trial)
        per_frame_fp = rng.binomial(objects, rng.beta(2.0, 6.0, size=frames)).tolist()
        fp = _fp_summary(build, per_frame_fp, objects, settings.model_copy(update={"seed": trial}), seed=trial)
        covered += fp.fp_rate_low <= truth <= fp.fp_rate_high
    print(f"FP-rate 95 % interval coverage in 100 trials: {covered}")
    assert covered >= 90, covered
