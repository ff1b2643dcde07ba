"""Export a finished run for the reference tools (``omnibench export RUN --to mot|coco|cvat [--gt]``).

Layout under the output folder (``docs/metrics.md``, Exporting to TrackEval / MOTChallenge):

* ``mot``: ``trackers/<detector+tracker>/data/<clip>.txt`` (MOTChallenge results, one per tracker method and clip)
  and ``seqmap.txt``; with ``gt``, ``gt/<clip>/gt/gt.txt`` and ``gt/<clip>/seqinfo.ini`` (TrackEval's
  ``MotChallenge2DBox`` with ``GT_FOLDER=<out>/gt``, ``TRACKERS_FOLDER=<out>/trackers``, ``SKIP_SPLIT_FOL=True``,
  ``SEQMAP_FILE=<out>/seqmap.txt``);
* ``coco``: ``detections/<detector>/<clip>.json`` (COCO results: ``image_id``, ``category_id`` 0, ``bbox``,
  ``score``; detections carry no class) and, with ``gt``, ``gt/<clip>.json``;
* ``cvat``: ``trackers/<detector+tracker>/<clip>.xml`` (CVAT for video 1.1, one track per track id) and, with
  ``gt``, ``gt/<clip>.xml``.

Everything is written in the image the methods worked in (the processing size; ground truth scaled to it as
evaluation scales it) and holds the scored frames only (the clip's evaluated range without the run's warm-up;
the ground truth records that range), with box values written exactly (the shortest text of each double): a tool
reading the export scores what omnibench scored.
"""

from __future__ import annotations

import dataclasses
import json
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from omnibench import storage
from omnibench.camera.seam import Box
from omnibench.clips.formats.coco import write_coco
from omnibench.clips.formats.cvat import write_cvat
from omnibench.clips.formats.mot import write_mot, write_mot_results
from omnibench.clips.model import Clip, ClipInfo, GroundTruthObject
from omnibench.errors import OmnibenchError
from omnibench.evaluation.ground_truth import scored_frames
from omnibench.rundir import RunDirectory
from omnibench.rundir.records import EvalJobEntry

TARGETS: tuple[str, ...] = ("mot", "coco", "cvat")


@dataclass(frozen=True)
class ExportedClip:
    """The ground truth of one clip as exported: in the processing image, scored frames only."""

    info: ClipInfo
    ground_truth: dict[int, tuple[GroundTruthObject, ...]]
    frames: tuple[int, int]


def export_run(run_dir: str | Path, out: str | Path, to: str, *, gt: bool = False) -> list[Path]:
    """Write the run's results (and with ``gt`` its ground truth) under ``out`` as format ``to``.

    Parameters
    ----------
    run_dir : str or Path
        A finished run directory.
    out : str or Path
        The export folder (created).
    to : {"mot", "coco", "cvat"}
        Target format (module docstring).
    gt : bool
        Also write each clip's ground truth.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    OmnibenchError
        For an unknown target, a run with nothing to export in that format (``mot`` and ``cvat`` need trackers),
        or a clip whose files are gone.
    """
    if to not in TARGETS:
        raise OmnibenchError("--to", f"unknown target format {to!r} (choose from {', '.join(TARGETS)})")
    run = RunDirectory(Path(run_dir))
    out = Path(out)
    warmup = run.config.evaluation.warmup_frames
    entries = run.eval_jobs()
    if to in ("mot", "cvat") and not any(e.trackers for e in entries):
        raise OmnibenchError(str(run.path), f"no tracker ran in this run: {to} exports tracks (use --to coco for "
                             "detections)")
    written: list[Path] = []
    clips: dict[str, ExportedClip] = {}
    for entry in entries:
        size, _periodic = run.image_size(entry)
        if entry.clip_id not in clips:
            clips[entry.clip_id] = exported_clip(run.open_clip(entry.clip_id), size, warmup)
        clip = clips[entry.clip_id]
        written += _results(run, entry, clip, out, to)
    if to == "mot":
        written.append(storage.write_text(out / "seqmap.txt", "name\n" + "".join(f"{c}\n" for c in clips)))
    if gt:
        for clip_id, clip in clips.items():
            written.append(_ground_truth(clip, out, to, clip_id))
    return written


def exported_clip(clip: Clip, image_size: tuple[int, int], warmup_frames: int) -> ExportedClip:
    """``clip``'s ground truth in the ``image_size`` image, in its scored frames, as evaluation scales it."""
    frames = scored_frames(clip.info, warmup_frames)
    ref_w, ref_h = clip.info.ref_size
    sx, sy = image_size[0] / ref_w, image_size[1] / ref_h
    ground_truth = {f: tuple(dataclasses.replace(o, box=o.box.scaled(sx, sy)) for o in objs)
                    for f, objs in clip.ground_truth.items() if frames[0] <= f < frames[1] and objs}
    info = dataclasses.replace(clip.info, frame_size=tuple(image_size), reference_size=None,
                               evaluated_frames=frames if frames[1] > frames[0] else None)
    return ExportedClip(info, ground_truth, frames)


def method_folder(label: str) -> str:
    """A method label as a folder name (characters other than letters, digits, ``+-_.=,[]`` become ``_``)."""
    return re.sub(r"[^A-Za-z0-9+\-_.=,\[\]]", "_", label)


def _scored(table: pd.DataFrame, frames: tuple[int, int]) -> pd.DataFrame:
    return table[(table["frame"] >= frames[0]) & (table["frame"] < frames[1])]


def _results(run: RunDirectory, entry: EvalJobEntry, clip: ExportedClip, out: Path, to: str) -> list[Path]:
    written = []
    if to == "coco":
        dets = _scored(run.detections(entry), clip.frames)
        rows = [{"image_id": int(f) + 1, "category_id": 0, "bbox": [float(x), float(y), float(w), float(h)],
                 "score": float(s)} for f, x, y, w, h, s in zip(dets["frame"], dets["x"], dets["y"], dets["w"],
                                                                dets["h"], dets["score"], strict=True)]
        path = out / "detections" / method_folder(entry.detector) / f"{entry.clip_id}.json"
        written.append(storage.write_text(path, json.dumps(rows)))
        return written
    for tracker in entry.trackers:
        tracks = _scored(run.tracks(entry, tracker), clip.frames)
        folder = out / "trackers" / method_folder(f"{entry.detector}+{tracker}")
        if to == "mot":
            written.append(write_mot_results(folder / "data" / f"{entry.clip_id}.txt", tracks, exact=True))
        else:
            objects: dict[int, list[GroundTruthObject]] = {}
            boxed = tracks.dropna(subset=["x", "y", "w", "h"])
            for f, t, x, y, w, h in zip(boxed["frame"], boxed["track_id"], boxed["x"], boxed["y"], boxed["w"],
                                        boxed["h"], strict=True):
                objects.setdefault(int(f), []).append(GroundTruthObject(int(t), "other", Box(x, y, w, h)))
            written.append(write_cvat(folder / f"{entry.clip_id}.xml", clip.info, _frozen(objects)))
    return written


def _frozen(objects: Mapping[int, list[GroundTruthObject]]) -> dict[int, tuple[GroundTruthObject, ...]]:
    return {f: tuple(v) for f, v in objects.items()}


def _ground_truth(clip: ExportedClip, out: Path, to: str, clip_id: str) -> Path:
    if to == "mot":
        return write_mot(out / "gt" / clip_id, clip.info, clip.ground_truth, exact=True)
    if to == "coco":
        names = [f"{clip_id}/{i:06d}.png" for i in range(clip.info.num_frames)]
        return write_coco(out / "gt" / f"{clip_id}.json", clip.info, clip.ground_truth, image_files=names)
    return write_cvat(out / "gt" / f"{clip_id}.xml", clip.info, clip.ground_truth)
