"""Combining a run says what it is bootstrapping: each method of the run, then each clip, and nothing else changes."""

from __future__ import annotations

from omnibench.camera.seam import Box
from omnibench.clips.model import GroundTruthObject
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job


def _jobs(build, settings):
    box = Box(100.0, 100.0, 20, 40)
    out = []
    for clip_id in ("a", "b"):
        gt = {f: [GroundTruthObject(1, "pedestrian", box, distance_m=7.0)] for f in range(20)}
        clip = build.make_clip(gt, num_frames=20, size=(1000, 500), clip_id=clip_id)
        for label, frames in (("d1", range(20)), ("d2", range(0, 20, 2))):
            rec = build.record({f: [box] if f in frames else [] for f in range(20)}, (1000, 500))
            out.append(evaluate_job(clip, rec.detection_table(), None, rec.timing_table(), image_size=(1000, 500),
                                    periodic=False, settings=settings, pixel=None, detector_label=label))
    return out


def test_each_method_then_each_clip_is_announced_and_the_result_is_the_same(build, tmp_path):
    from omnibench import rundir

    settings = EvaluationSettings(bootstrap=50)
    jobs = _jobs(build, settings)
    said: list[str] = []
    with_steps = combine(jobs, settings, step=said.append)
    assert said == ["method d1 (1/2)", "method d2 (2/2)", "clip a (1/2)", "clip b (2/2)"]
    assert set(with_steps.by_clip) == {"a", "b"}
    quiet = rundir.write_metrics(tmp_path / "quiet", combine(jobs, settings))
    told = rundir.write_metrics(tmp_path / "told", with_steps)
    assert told.read_bytes() == quiet.read_bytes()


def test_clip_parts_made_elsewhere_give_the_same_combination(build, tmp_path):
    from omnibench import rundir
    from omnibench.evaluation.api import combine_clip

    settings = EvaluationSettings(bootstrap=50)
    jobs = _jobs(build, settings)
    asked: list[str] = []

    def made_elsewhere():
        asked.append("by clip")
        return {clip: combine_clip(jobs, settings, clip) for clip in ("b", "a")}

    elsewhere = combine(jobs, settings, by_clip=made_elsewhere)
    assert asked == ["by clip"] and list(elsewhere.by_clip) == ["a", "b"]  # the jobs' clip order
    here = rundir.write_metrics(tmp_path / "here", combine(jobs, settings))
    assert rundir.write_metrics(tmp_path / "elsewhere", elsewhere).read_bytes() == here.read_bytes()
    one_clip = [j for j in jobs if j.clip_id == "a"]
    assert combine(one_clip, settings, by_clip=made_elsewhere).by_clip == {} and asked == ["by clip"]
