"""[S2]'s tables and claims of a run with an ``s2:`` section (``docs/s2.md``), written as ``s2.json``.

After the run's combine, each cell of [S2]'s track-success tables (still / moving camera x without /
with the classifier) is counted clip by clip from the stored track tables
(:func:`omnibench.evaluation.track_success.track_success`), the classifier's test confusion is taken
from the run's training record (:mod:`omnibench.runner.training`), and [S2]'s claims are decided on
both (:func:`omnibench.paper.s2.decide_s2`). ``s2.json`` holds all three; the report's [S2] section
shows it.
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import Any

from omnibench import storage
from omnibench.errors import OmnibenchError
from omnibench.evaluation.claims import Claim
from omnibench.paper.s2 import ClassifierCounts, ClipCount, S2View, decide_s2
from omnibench.runner.training import TrainingRecord, load_training

#: The run directory's record of [S2]'s tables and claims.
S2_RECORD = "s2.json"


def _cell_counts(run: Any, clip_ids: list[str], method: str, settings: Any) -> list[ClipCount]:
    from omnibench.evaluation.ground_truth import ground_truth_table, scored_frames
    from omnibench.evaluation.track_success import track_success

    detector, _, tracker = method.partition("+")
    out = []
    for clip_id in clip_ids:
        entry = run.eval_job(clip_id, detector)
        size, periodic = run.image_size(entry)
        clip = run.open_clip(clip_id)
        frames = scored_frames(clip.info, settings.warmup_frames)
        gt = ground_truth_table(clip, tuple(size), frames)
        tracks = run.tracks(entry, tracker)
        tracks = tracks[(tracks["frame"] >= frames[0]) & (tracks["frame"] < frames[1])]
        counted = track_success(gt, tracks, float(size[0]) if periodic else None)
        out.append(ClipCount(clip_id, counted.success, counted.total))
    return out


def s2_view(run_dir: Path, cfg: Any) -> S2View:
    """What the run measured of [S2]'s tables (the config's ``s2`` section names the cells)."""
    from omnibench.rundir import RunDirectory

    run = RunDirectory(run_dir)
    cells = cfg.s2
    settings = cfg.evaluation
    records = load_training(run_dir)
    classified = cells.with_classifier.partition("+")[0]
    record = next((r for r in records if r.label == classified), None)
    view_cells = {}
    for camera in ("still", "moving"):
        for with_classifier, method in ((False, cells.without_classifier), (True, cells.with_classifier)):
            view_cells[(camera, with_classifier)] = _cell_counts(run, list(getattr(cells, camera)), method, settings)
    return S2View(_counts(record), view_cells, settings.seed, settings.bootstrap, settings.confidence)


def _counts(record: TrainingRecord | None) -> ClassifierCounts | None:
    if record is None:
        return None
    vehicles, others = record.train_size
    return ClassifierCounts(record.label, sum(c.kept_vehicles for c in record.test), sum(c.vehicles for c in record.test),
                            sum(c.dropped_others for c in record.test), sum(c.others for c in record.test),
                            vehicles, others)


def write_s2(run_dir: Path, cfg: Any) -> list[Claim]:
    """Count [S2]'s cells, decide its claims and write :data:`S2_RECORD`; the claims."""
    view = s2_view(run_dir, cfg)
    claims = decide_s2(view)
    rates = {k: asdict(m) for k, m in view.classifier_rates().items()}
    cells = [{"camera": camera, "classifier": classified, "clips": [asdict(c) for c in counts]}
             for (camera, classified), counts in view.cells.items()]
    storage.write_json(Path(run_dir) / S2_RECORD, {
        "classifier": asdict(view.classifier) if view.classifier is not None else None,
        "classifier_rates": rates, "cells": cells, "claims": [c.to_dict() for c in claims]})
    return claims


def read_s2(run_dir: Path) -> dict[str, Any] | None:
    """The run's ``s2.json`` (None when the run has none)."""
    path = Path(run_dir) / S2_RECORD
    if not path.is_file():
        return None
    data = storage.read_json(path)
    if not isinstance(data, dict) or not {"cells", "claims", "classifier_rates"} <= set(data):
        raise OmnibenchError(str(path), "not an [S2] record")
    return data
