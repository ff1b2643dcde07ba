"""The galleries' faster seams give what the slower ones gave: clip info from a file's head, crops cut by a worker,
the seeded choice of cases.

``native.read_native_frames`` (the head of a native annotation file) gives the info and frames
``read_native`` gives; ``RunDirectory.clip_frames`` the clip info ``open_clip`` gives;
``figures.later.elsewhere`` runs a call in a report worker process with the result it has in place;
``gallery.clip_crops`` made there are the JPEGs made here; ``failures.failure_cases`` chooses the cases a
plain per-group pandas reference chooses on random match tables.
"""

from __future__ import annotations

import json
import math
import zlib
from concurrent.futures import Future
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from omnibench.clips.formats.native import read_native, read_native_frames
from omnibench.clips.loader import open_source, open_source_frames
from omnibench.clips.model import Clip
from omnibench.clips.synth.generate import generate_clip
from omnibench.clips.synth.presets import scene_for
from omnibench.errors import OmnibenchError
from omnibench.evaluation.detection_rate import assign_bins, bin_labels
from omnibench.reporting.failures import FN, FP, FailureCase, failure_cases
from omnibench.reporting.figures.later import elsewhere, figure_processes, in_processes
from omnibench.reporting.gallery import clip_crops

SIZE = (160, 80)


@pytest.fixture(scope="module")
def annotation(tmp_path_factory) -> Path:
    folder: Path = tmp_path_factory.mktemp("head_clip")
    return Path(generate_clip(scene_for("sunny"), folder / "clip", seed=5, seconds=4.0, fps=10, size=(320, 160)))


def test_the_head_of_a_native_file_gives_the_info_and_frames_of_the_whole(annotation):
    whole, head = read_native(annotation), read_native_frames(annotation)
    assert head.info == whole.info
    assert head.ground_truth == {} and whole.ground_truth  # the rows are not read
    assert [np.array_equal(a, b) for a, b in zip(head.frames(), whole.frames(), strict=True)] == [True] * len(
        head.open_frames)
    by_run = open_source_frames("path", annotation, None, "other-id")
    assert by_run.info == open_source("path", annotation, None, "other-id").info
    assert by_run.info.clip_id == "other-id"


def test_a_file_written_in_another_order_or_broken_in_its_head_reads_as_in_full(annotation, tmp_path):
    doc = json.loads(annotation.read_text())
    reordered = tmp_path / "clip.omnibench.json"
    for name in ("frames.obf",):
        (tmp_path / name).symlink_to(annotation.parent / name)
    doc = {"objects": doc["objects"], **{k: v for k, v in doc.items() if k != "objects"}}
    doc["frames"] = "frames.obf"
    doc["labels"] = doc["roi"] = None
    reordered.write_text(json.dumps(doc))
    assert read_native_frames(reordered).info == read_native(reordered).info
    broken = tmp_path / "broken.omnibench.json"
    for text in ('{"format": "omnibench-clip", "schema_version": 1,}', '{"format": "omnibench-clip" "info": {}}',
                 '[1, 2]'):
        broken.write_text(text)
        with pytest.raises(OmnibenchError) as head_error:
            read_native_frames(broken)
        with pytest.raises(OmnibenchError) as whole_error:
            read_native(broken)
        assert (head_error.value.where, head_error.value.what) == (whole_error.value.where, whole_error.value.what)


def test_the_run_gives_the_info_of_the_opened_clip(scene_run):
    from omnibench.rundir import RunDirectory

    light, full = RunDirectory(scene_run), RunDirectory(scene_run)
    for entry in light.jobs.clips:
        assert light.clip_info(entry.clip_id) == full.open_clip(entry.clip_id).info
        assert light.clip_frames(entry.clip_id).ground_truth == {}
        assert full.clip_frames(entry.clip_id) is full.open_clip(entry.clip_id)  # an opened clip is reused


def _square(x: int) -> int:
    if x < 0:
        raise ValueError(f"negative {x}")
    return x * x


def test_elsewhere_runs_in_a_worker_with_the_result_in_place(annotation):
    here = elsewhere(_square, 7)
    assert not in_processes() and here.done() and here.result() == 49
    failed = elsewhere(_square, -1)
    assert isinstance(failed, Future) and isinstance(failed.exception(), ValueError)
    clip = read_native_frames(annotation)
    cases = [("m", FailureCase(FN, "c", f, "car", "5-10", (10.0 + 7 * f, 40.0, 8.0, 12.0), 7.0)) for f in (0, 3, 9)]
    cases += [("m", FailureCase(FP, "c", 12, "no object", "unknown", (155.0, 2.0, 9.0, 5.0), math.nan))]
    cases += [("m", FailureCase(FN, "c", 10_000, "car", "5-10", (1.0, 1.0, 4.0, 4.0), 7.0))]  # past the end
    in_place = clip_crops(Clip(info=clip.info, open_frames=clip.open_frames), SIZE, True, cases)
    with figure_processes(2):
        assert in_processes()
        worker = elsewhere(clip_crops, Clip(info=clip.info, open_frames=clip.open_frames), SIZE, True, cases)
        assert elsewhere(_square, 3).result() == 9
        with pytest.raises(ValueError, match="negative"):
            elsewhere(_square, -2).result()
        made = worker.result()
    assert made == in_place and in_place[-1] is None
    assert all(isinstance(j, bytes) and j.startswith(b"\xff\xd8") for j in in_place[:-1])


def _reference(matches, edges, seed, method, distance_of, per_group):
    """The choice written per group with pandas: sort, group, shuffle, distinct objects first."""
    fn_rows, fp_rows = [], []
    for clip_id, t in matches:
        gt = t[(t["kind"] == "gt") & (t["status"] == "missed")]
        fn_rows.append(pd.DataFrame({"clip_id": clip_id, "frame": gt["frame"].to_numpy(np.int64),
                                     "cls": gt["cls"].astype(str).to_numpy(object), "bin": gt["bin"].astype(str),
                                     "x": gt["x"], "y": gt["y"], "w": gt["w"], "h": gt["h"],
                                     "distance_m": gt["distance_m"], "object": gt["object"].to_numpy(np.int64)}))
        det = t[(t["kind"] == "det") & (t["status"] == "fp")]
        d = distance_of(clip_id, det[["x", "y", "w", "h"]].to_numpy(float))
        fp_rows.append(pd.DataFrame({"clip_id": clip_id, "frame": det["frame"].to_numpy(np.int64), "cls": "no object",
                                     "bin": assign_bins(d, edges), "x": det["x"], "y": det["y"], "w": det["w"],
                                     "h": det["h"], "distance_m": d, "object": -1}))
    order = {label: i for i, label in enumerate(bin_labels(edges))}
    out = []
    for kind, parts in ((FN, fn_rows), (FP, fp_rows)):
        rows = pd.concat([p.reset_index(drop=True) for p in parts if len(p)], ignore_index=True)
        rows = rows.sort_values(["clip_id", "frame", "x", "y"], kind="stable").reset_index(drop=True)
        owner = list(zip(rows["clip_id"], rows["object"], strict=True))
        for (cls, label), at in sorted(rows.groupby(["cls", "bin"]).indices.items(),
                                       key=lambda kv: (kv[0][0], order.get(kv[0][1], len(order)))):
            rng = np.random.default_rng([seed, zlib.crc32(f"{method}|{kind}|{cls}|{label}".encode())])
            shuffled = list(rng.permutation(len(at)))
            if kind == FN and len(at) > per_group:
                seen: set = set()
                first = [k for k in shuffled if owner[at[k]] not in seen and not seen.add(owner[at[k]])]
                shuffled = first + [k for k in shuffled if k not in set(first)]
            picks = sorted(shuffled[:per_group])
            out.append((kind, cls, label, len(at), [(rows["clip_id"][at[k]], int(rows["frame"][at[k]]),
                                                     float(rows["x"][at[k]]), int(rows["object"][at[k]]))
                                                    for k in picks]))
    return out


def _random_table(rng: np.random.Generator, n: int) -> pd.DataFrame:
    gt = rng.random(n) < 0.6
    return pd.DataFrame({
        "kind": np.where(gt, "gt", "det"),
        "frame": rng.integers(0, 40, n), "object": np.where(gt, rng.integers(0, 9, n), -1),
        "cls": np.where(gt, rng.choice(["car", "pedestrian", "cyclist"], n), None),
        "distance_m": np.where(gt, rng.uniform(1, 40, n), np.nan),
        "x": rng.integers(0, 30, n).astype(float), "y": rng.integers(0, 3, n).astype(float),
        "w": rng.uniform(2, 9, n), "h": rng.uniform(2, 9, n),
        "status": np.where(gt, rng.choice(["missed", "matched"], n), rng.choice(["fp", "tp", "duplicate"], n)),
    }).assign(bin=lambda t: np.where(gt, assign_bins(t["distance_m"].to_numpy(), [0, 5, 10, 20]), None))


@pytest.mark.parametrize("seed", [0, 1, 7])
def test_the_choice_is_the_per_group_references(seed):
    rng = np.random.default_rng(seed)
    matches = [(clip_id, _random_table(rng, int(rng.integers(50, 400)))) for clip_id in ("b-clip", "a-clip", "c")]
    edges = [0, 5, 10, 20]

    def distance(clip_id: str, boxes: np.ndarray) -> np.ndarray:
        return np.where(boxes[:, 0] < 10, np.nan, boxes[:, 0] + len(clip_id))

    groups = failure_cases(matches, edges, seed=seed, method="m", distance_of=distance, per_group=4)
    got = [(g.kind, g.cls, g.bin, g.total, [(c.clip_id, c.frame, c.box[0], c.object_key) for c in g.cases])
           for g in groups]
    assert got == _reference(matches, edges, seed, "m", distance, 4)
    assert any(len(g.cases) == 4 < g.total for g in groups)  # groups larger than the bound are sampled
