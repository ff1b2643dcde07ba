"""``omnibench export``: TrackEval reads the export and gets omnibench's numbers.

A small synthetic run (the hand-made scene clip as a perspective clip whose objects stay in the image, IoU matching, the proposed detector with
the paper's tracker) is exported in TrackEval's MOTChallenge layout; TrackEval's HOTA, CLEAR and Identity on it
equal the run's metrics.json to 1e-9 (omnibench's ``matches`` is TrackEval's CLR_TP), and the export read back
with ``clips add`` and scored with ``evaluate`` gives the run's own numbers.
"""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import numpy as np
import pytest

from omnibench.cli import main
from omnibench.evaluation.results import RunEvaluation
from tests.reporting import scene_runs
from tests.reporting.scene_runs import cache_at, write_scene_clip

trackeval = pytest.importorskip("trackeval", reason="trackeval (installed --no-deps) is needed for the parity test")

METHOD = "proposed+paper_kalman"


@pytest.fixture(scope="module")
def iou_run(tmp_path_factory) -> Path:
    from omnibench.api import run

    folder = tmp_path_factory.mktemp("export_run")
    # the scene with a slower vehicle, which stays inside the image (a perspective clip does not wrap)
    slow = tuple((*o[:6], 1.0, *o[7:]) if o[1] == "vehicle" else o for o in scene_runs.OBJECTS)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(scene_runs, "OBJECTS", slow)
        clip = write_scene_clip(folder / "clip")
    doc = json.loads(clip.read_text())
    doc["info"]["projection"] = "perspective"  # TrackEval has no periodic images
    clip.write_text(json.dumps(doc))
    config = folder / "export.yaml"
    config.write_text(textwrap.dedent(f"""\
        name: export
        clips:
          - path: {clip}
            id: scene
        detectors:
          - name: proposed
        trackers:
          - name: paper_kalman
            detectors: [proposed]
        evaluation:
          matching: iou
          bootstrap: 0
          warmup_frames: 10
          timing_warmup_frames: 2
        report:
          formats: []
        output:
          runs_dir: {folder / 'runs'}
        """))
    with cache_at(folder / "cache"):
        outcome = run(config, workers=1, executor="local")
    assert outcome.status == "finished", outcome.failures
    return Path(outcome.run_dir)


def run_trackeval(out: Path) -> dict:
    eval_cfg = {"USE_PARALLEL": False, "PRINT_RESULTS": False, "PRINT_CONFIG": False, "TIME_PROGRESS": False,
                "OUTPUT_SUMMARY": False, "OUTPUT_DETAILED": False, "PLOT_CURVES": False, "LOG_ON_ERROR": None}
    ds_cfg = {"GT_FOLDER": str(out / "gt"), "TRACKERS_FOLDER": str(out / "trackers"),
              "OUTPUT_FOLDER": str(out / "te"), "TRACKERS_TO_EVAL": [METHOD], "SKIP_SPLIT_FOL": True,
              "SEQMAP_FILE": str(out / "seqmap.txt"), "DO_PREPROC": False, "PRINT_CONFIG": False,
              "CLASSES_TO_EVAL": ["pedestrian"]}
    metrics = [trackeval.metrics.HOTA(), trackeval.metrics.CLEAR({"THRESHOLD": 0.5, "PRINT_CONFIG": False}),
               trackeval.metrics.Identity({"THRESHOLD": 0.5, "PRINT_CONFIG": False})]
    res, _ = trackeval.Evaluator(eval_cfg).evaluate([trackeval.datasets.MotChallenge2DBox(ds_cfg)], metrics)
    return res["MotChallenge2DBox"][METHOD]["COMBINED_SEQ"]["pedestrian"]


@pytest.mark.slow
def test_trackeval_on_the_export_equals_the_run(iou_run, tmp_path, capsys):
    out = tmp_path / "export"
    main(["export", str(iou_run), "--to", "mot", "--gt", "--out", str(out)])
    assert (out / "gt" / "scene" / "gt" / "gt.txt").is_file() and (out / "gt" / "scene" / "seqinfo.ini").is_file()
    assert (out / "trackers" / METHOD / "data" / "scene.txt").is_file()
    ref = run_trackeval(out)
    t = RunEvaluation.load(iou_run / "metrics.json").methods[METHOD].tracking
    assert t.clear["matches"] > 0 and ref["CLEAR"]["CLR_FP"] + ref["CLEAR"]["CLR_FN"] > 0
    for key, name in (("hota", "HOTA"), ("deta", "DetA"), ("assa", "AssA"), ("loca", "LocA")):
        assert t.hota[key] == pytest.approx(float(np.mean(ref["HOTA"][name])), abs=1e-9), key
    assert t.clear["mota"] == pytest.approx(ref["CLEAR"]["MOTA"], abs=1e-9)
    assert t.clear["motp"] == pytest.approx(ref["CLEAR"]["MOTP"], abs=1e-9)
    assert t.clear["idf1"] == pytest.approx(ref["Identity"]["IDF1"], abs=1e-9)
    assert (t.clear["matches"], t.clear["fp"], t.clear["fn"], t.clear["idsw"]) == (
        ref["CLEAR"]["CLR_TP"], ref["CLEAR"]["CLR_FP"], ref["CLEAR"]["CLR_FN"], ref["CLEAR"]["IDSW"])

    # round trip: the exported ground truth registered with clips add (with the clip's frames), the exported
    # tracks scored by evaluate on that manifest
    manifest = tmp_path / "scene.yaml"
    main(["clips", "add", str(out / "gt" / "scene"), "--frames", str(iou_run.parents[1] / "clip" / "frames"),
          "--fps", "15", "--out", str(manifest)])
    metrics = tmp_path / "m.json"
    main(["evaluate", "--gt", str(manifest), "--pred", str(out / "trackers" / METHOD / "data" / "scene.txt"),
          "--matching", "iou", "-o", str(metrics)])
    back = next(iter(RunEvaluation.load(metrics).methods.values())).tracking
    for key in ("mota", "idf1", "idsw", "matches", "fp", "fn"):
        assert back.clear[key] == pytest.approx(t.clear[key], abs=1e-9), key
    assert back.hota["hota"] == pytest.approx(t.hota["hota"], abs=1e-9)


def test_export_without_trackers_is_refused_for_mot(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["export", str(tmp_path / "nope"), "--to", "mot", "--out", str(tmp_path / "x")])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ")
