"""The readings of [P] a run makes: re-scored metrics equal a run with those settings, cached, worker-independent."""

from __future__ import annotations

import json

import pytest

import omnibench
from omnibench.paper.reading_record import ReadingsRecord
from omnibench.paper.readings import rescoring_readings
from omnibench.rundir import RunDirectory
from tests.runner.conftest import metrics_of, tiny_config, without_timing


def reading_metrics(run_dir, reading_id):
    record = ReadingsRecord.load(run_dir)
    return without_timing(json.loads((run_dir / record.get(reading_id).metrics).read_text()))


#: Evaluation lines of a run made directly with a re-scoring reading's settings.
SETTINGS = {"box_overlap": ["matching: box_overlap"], "gt_margin_8": ["gt_margin_px: 8"],
            "iou_0.5": ["matching: iou", "iou_threshold: 0.5"]}


@pytest.mark.slow
def test_rescoring_readings_equal_runs_with_their_settings_cached_and_worker_independent(tmp_path, shared_cache):
    cfg = tiny_config(tmp_path, seconds=5, readings=True)
    first = omnibench.run(cfg, workers=1)
    assert first.status == "finished", first.failures
    record = ReadingsRecord.load(first.run_dir)
    assert [r.id for r in record.readings] == [r.id for r in rescoring_readings()]
    assert all(r.status == "done" for r in record.readings), [(r.id, r.reason) for r in record.readings]
    assert ReadingsRecord.from_json(record.to_json()) == record
    by_id = {r.id: r for r in record.readings}
    assert by_id["default"].metrics == by_id["frame_level"].metrics == "metrics.json"
    assert by_id["frame_level"].level == "frame" and by_id["frame_level"].jobs == by_id["default"].jobs
    box = by_id["box_overlap"]
    assert box.metrics == "readings/box_overlap/metrics.json" and len(box.jobs) == 2
    assert [(c.key, c.before, c.after) for c in box.changes] == [("evaluation.matching", "centre_in_box",
                                                                  "box_overlap")]
    assert set(box.jobs).isdisjoint(by_id["default"].jobs)  # evaluation jobs of their own, in the run's jobs/
    assert all((first.run_dir / "jobs" / j / "job.json").is_file() for j in box.jobs)
    assert RunDirectory(first.run_dir).reading_evaluation("box_overlap").settings.matching == "box_overlap"

    # the numbers of a reading are those of a run made with its settings, computed afresh (force)
    for reading_id, lines in SETTINGS.items():
        text = cfg.read_text().replace("  warmup_frames: 10\n", "".join(f"  {x}\n" for x in ["warmup_frames: 10",
                                                                                             *lines]))
        text = text.replace("name: tiny", "name: alone") + "robustness:\n  rescore: false\n"
        path = tmp_path / f"alone-{reading_id}.yaml"
        path.write_text(text)
        alone = omnibench.run(path, workers=1, force=True)
        assert alone.computed == 4 and not (alone.run_dir / "readings.json").exists()
        assert [e["job_id"] for e in json.loads((alone.run_dir / "jobs.json").read_text())["evaluate"]] \
            == list(by_id[reading_id].jobs)  # the same job identities: a reading is cached like any run
        alone_metrics = metrics_of(alone.run_dir)
        alone_claims = {c["id"]: c["verdict"] for c in alone_metrics.pop("claims")}
        assert reading_metrics(first.run_dir, reading_id) == {**alone_metrics, "claims": []}, reading_id
        # the run's claims carry, for this reading, the verdicts a run with its settings decides
        assert {c["id"]: c["readings"][reading_id] for c in metrics_of(first.run_dir)["claims"]} == alone_claims

    jobs = 2 + 2 + 2 * sum(bool(r.evaluation) for r in rescoring_readings())  # detect, evaluate, readings' evaluate
    two = omnibench.run(cfg, workers=2, force=True)
    assert two.computed == jobs
    again = omnibench.run(cfg, workers=1)
    assert again.computed == 0 and again.reused == jobs
    for r in record.readings:
        assert reading_metrics(two.run_dir, r.id) == reading_metrics(first.run_dir, r.id), r.id
        assert reading_metrics(again.run_dir, r.id) == reading_metrics(first.run_dir, r.id), r.id


def test_a_run_without_rescoring_writes_no_record(tmp_path, shared_cache):
    outcome = omnibench.run(tiny_config(tmp_path, seconds=5), workers=1)
    assert not (outcome.run_dir / "readings.json").exists() and not (outcome.run_dir / "readings").exists()
    assert RunDirectory(outcome.run_dir).readings is None


@pytest.mark.slow
def test_a_robustness_config_makes_every_rerun_reading(tmp_path, shared_cache):
    """fps_25, width_640 and tuned_thresholds end to end on a tiny clip (each a run of its own in readings/)."""
    robustness = """
    robustness:
      rescore: false
      readings: [fps_25, width_640, tuned_thresholds]
      calibration: {synthetic: sunny, seed: 904, seconds: 4, size: 640x320}
      tune:
        target: proposed
        methods:
          con1: {parameters: [frame_threshold, background_threshold], values: [15, 25]}
    """
    cfg = tiny_config(tmp_path, seconds=4, second_detector="con1", extra=robustness.strip())
    cfg.write_text(cfg.read_text().replace("  - name: con1\n    params: {processing_width: 640}",
                                           "  - name: con1\n    params: {processing_width: 640, init_frames: 10}"))
    outcome = omnibench.run(cfg, workers=2)
    assert outcome.status == "finished", outcome.failures
    record = ReadingsRecord.load(outcome.run_dir)
    assert [r.id for r in record.readings] == ["default", "fps_25", "width_640", "tuned_thresholds"]
    assert all(r.status == "done" for r in record.readings), [(r.id, r.reason) for r in record.readings]
    fps, width, tuned = (record.get(i) for i in ("fps_25", "width_640", "tuned_thresholds"))
    assert {c.key: (c.before, c.after) for c in fps.changes} == {"clips[0].fps": (10.0, 25.0),
                                                                "evaluation.warmup_frames": (10, 25)}
    assert {c.key: (c.before, c.after) for c in width.changes} == {
        "detectors[0].params.processing_width": (640, 640), "detectors[1].params.processing_width": (640, 640)}
    for r in (fps, width, tuned):
        run = RunDirectory(outcome.run_dir / r.run)
        assert run.manifest.status == "finished" and not (outcome.run_dir / r.run / "report.html").exists()
        assert (outcome.run_dir / r.metrics).is_file() and run.readings is None
    fps_run = RunDirectory(outcome.run_dir / fps.run)
    assert fps_run.evaluation.methods["proposed"].clips == ["sunny-s3"]
    assert fps_run.config.clips[0].fps == 25.0
    cal = tuned.calibration
    assert cal.clip == "sunny-s904" and cal.target == "proposed" and 0 <= cal.target_rate <= 1
    (con1,) = cal.methods
    assert con1.parameters == ("frame_threshold", "background_threshold") and len(con1.candidates) == 2
    best = min(con1.candidates, key=lambda c: abs(c.rate - cal.target_rate)).value
    assert con1.chosen == best
    assert {c.key: c.after for c in tuned.changes} == {"detectors[1].params.frame_threshold": best,
                                                      "detectors[1].params.background_threshold": best}
    calibration_run = RunDirectory(outcome.run_dir / cal.run)
    assert [c.clip_id for c in calibration_run.jobs.clips] == ["sunny-s904"]  # never a scored clip
    again = omnibench.run(cfg, workers=1)
    assert again.computed == 0
