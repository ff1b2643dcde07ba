"""The report's tracking section reads only the detection and track columns it uses (``RunDirectory.track_tables``):
the same columns, rows and chunk-distinct track ids as the full detect tables, and the same position differences."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from omnibench.reporting.positions import (
    DETECTION_COLUMNS_USED,
    MATCH_COLUMNS_USED,
    TRACK_COLUMNS_USED,
    position_differences,
    track_classes,
)
from omnibench.reporting.sections.tracking import _all_differences
from omnibench.rundir import RunDirectory
from tests.reporting.scene_runs import FRAMES, cache_at, scene_config, write_scene_clip


@pytest.fixture(scope="module")
def chunked_run(tmp_path_factory) -> Path:
    """The scene run with its clip split into three chunks (each chunk restarts its track ids)."""
    from omnibench.api import run

    folder = tmp_path_factory.mktemp("chunked_run")
    config = scene_config(folder, write_scene_clip(folder / "clip"))
    text = config.read_text().replace("  - name: mog2\n", "")  # the tracked detector alone
    config.write_text(text + f"executor:\n  chunk_frames: {FRAMES // 3}\n")
    with cache_at(folder / "cache"):
        outcome = run(config, workers=1, executor="local")
    assert outcome.status == "finished", outcome.failures
    return Path(outcome.run_dir)


def _tracked(run: RunDirectory):
    entries = [e for e in run.eval_jobs() if e.trackers]
    assert entries and all(len(e.detect_jobs) == 3 for e in entries)
    return entries


def test_track_tables_are_the_detect_tables_columns(chunked_run):
    run = RunDirectory(chunked_run)
    for entry in _tracked(run):
        full = run.detect_tables(entry, list(entry.trackers))
        light = run.track_tables(entry, list(entry.trackers), list(DETECTION_COLUMNS_USED), ["frame", "pred_x"])
        assert list(light.detections.columns) == list(DETECTION_COLUMNS_USED)
        pd.testing.assert_frame_equal(light.detections, full.detections[list(DETECTION_COLUMNS_USED)])
        for tracker in entry.trackers:
            columns = ["frame", "pred_x", "track_id"]  # track_id comes with every track table
            assert list(light.tracks[tracker].columns) == columns
            pd.testing.assert_frame_equal(light.tracks[tracker], full.tracks[tracker][columns])
            ids = light.tracks[tracker]["track_id"]
            assert ids.max() > 1_000_000  # a later chunk's ids are shifted past the first's
            assert not set(ids[light.tracks[tracker]["frame"] < FRAMES // 3]) & set(
                ids[light.tracks[tracker]["frame"] >= FRAMES // 3])


def test_the_sections_differences_are_those_of_the_full_tables(chunked_run):
    run = RunDirectory(chunked_run)
    got = _all_differences(run, run.evaluation, [])
    assert len(got) > 0
    parts = []
    for entry in _tracked(run):
        (w, _), periodic = run.image_size(entry)
        full = run.detect_tables(entry, list(entry.trackers))
        for tracker in entry.trackers:
            diffs = position_differences(full.tracks[tracker], full.detections,
                                         run.matches(entry, tracker, columns=list(MATCH_COLUMNS_USED)),
                                         float(w) if periodic else None)
            parts.append(diffs.reset_index(drop=True))
    want = pd.concat(parts, ignore_index=True)
    pd.testing.assert_frame_equal(got[list(want.columns)], want, check_exact=True)


def test_the_section_reads_the_columns_it_names(chunked_run, monkeypatch):
    run = RunDirectory(chunked_run)
    asked = []
    read = RunDirectory.track_tables

    def spy(self, entry, trackers, detection_columns, track_columns):
        asked.append((tuple(detection_columns), tuple(track_columns)))
        return read(self, entry, trackers, detection_columns, track_columns)

    monkeypatch.setattr(RunDirectory, "track_tables", spy)
    assert len(_all_differences(run, run.evaluation, [])) > 0
    assert asked and set(asked) == {(DETECTION_COLUMNS_USED, TRACK_COLUMNS_USED)}


def test_a_tracks_class_is_its_majority_objects_first_class():
    rows = [("gt", 0, None, 7, "cyclist"), ("gt", 0, None, 5, "vehicle"), ("gt", 1, None, 5, "pedestrian"),
            ("gt", 1, None, 7, "vehicle"), ("gt", 2, None, 9, None),
            ("track", 0, 1, 5, None), ("track", 1, 1, 5, None), ("track", 1, 1, 7, None),
            ("track", 0, 2, 7, None), ("track", 1, 2, 5, None),  # a tie: the lower object
            ("track", 2, 3, 9, None), ("track", 2, 4, -1, None)]
    matches = pd.DataFrame(rows, columns=["kind", "frame", "track_id", "object", "cls"]).astype(
        {"kind": "string", "track_id": "Int64", "object": "Int64", "cls": "string"})
    classes = track_classes(matches)
    assert classes.to_dict() == {1: "vehicle", 2: "vehicle", 3: classes[3]}  # object 5's first row says vehicle
    assert pd.isna(classes[3])  # object 9 has no class
