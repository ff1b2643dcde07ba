"""A track id twice in one frame: refused by default, or dropped and counted with a warning (``docs/formats.md``, ``duplicate_ids``)."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from omnibench.cli import app
from omnibench.clips.formats.coco import read_coco
from omnibench.clips.formats.mot import read_mot
from omnibench.clips.formats.options import ReadOptions
from omnibench.clips.groundtruth import GroundTruthBuilder
from omnibench.clips.loader import open_manifest
from omnibench.errors import OmnibenchError
from tests.clips.clips_factory import write_images
from tests.clips.test_clips_mot_ignore import SIZE, mot_folder

#: Frame 2 has id 3 twice (the fisheye sample's fault), frame 3 has it twice as well; ids 1 and 2 are clean.
ROWS = ["1,1,10,10,8,20,1,1,1", "1,3,40,10,8,20,1,1,1",
        "2,1,11,10,8,20,1,1,1", "2,3,40,10,8,20,1,1,1", "2,3,60,30,8,20,1,1,1",
        "3,1,12,10,8,20,1,1,1", "3,2,80,30,8,20,1,1,1", "3,3,41,10,8,20,1,1,1", "3,3,61,30,8,20,1,1,1"]


def test_the_refusal_names_the_row_and_the_option(tmp_path):
    with pytest.raises(OmnibenchError, match="duplicate track id 3 in frame 2 .*duplicate_ids: drop") as exc:
        read_mot(mot_folder(tmp_path, ROWS))
    assert exc.value.where.endswith("gt.txt:5 (frame 2)")


def test_drop_takes_every_row_of_the_id_out_of_scoring_and_counts_it(tmp_path):
    clip = read_mot(mot_folder(tmp_path, ROWS), ReadOptions(duplicate_ids="drop"))
    assert [(o.track_id, o.ignore) for o in clip.objects(0)] == [(1, False), (3, False)]  # frame 1 is clean
    for f, clean in ((1, [1]), (2, [1, 2])):
        assert [o.track_id for o in clip.objects(f) if not o.ignore] == clean
        dropped = [o for o in clip.objects(f) if o.ignore]
        assert len(dropped) == 2 and all(o.track_id is None and o.ignore_rule == "region" for o in dropped)
    assert clip.info.has_track_ids
    (warning,) = clip.warnings
    assert "gt.txt: duplicate_ids: drop: 4 rows in 2 frames where a track id appears more than once" in warning
    assert "first at " in warning and "gt.txt:5 (frame 2): track id 3" in warning


def test_a_clean_file_has_no_warning(tmp_path):
    clean = [r for r in ROWS if not r.startswith(("2,3,60", "3,3,61"))]
    assert read_mot(mot_folder(tmp_path, clean), ReadOptions(duplicate_ids="drop")).warnings == ()


def test_coco_drops_the_same_way(tmp_path):
    write_images(tmp_path / "images", 2, SIZE)
    images = [{"id": k + 1, "file_name": f"{k:06d}.png", "width": SIZE[0], "height": SIZE[1], "frame_id": k}
              for k in range(2)]
    boxes = [(1, 1, 10), (1, 7, 30), (1, 7, 60), (2, 7, 30)]  # (image, track id, x): id 7 twice in the first image
    anns = [{"id": n + 1, "image_id": i, "category_id": 1, "bbox": [x, 10, 8, 20], "track_id": t}
            for n, (i, t, x) in enumerate(boxes)]
    path = tmp_path / "coco.json"
    path.write_text(json.dumps({"images": images, "annotations": anns,
                                "categories": [{"id": 1, "name": "person"}]}))
    with pytest.raises(OmnibenchError, match="duplicate_ids: drop"):
        read_coco(path)
    clip = read_coco(path, ReadOptions(duplicate_ids="drop"))
    assert [(o.track_id, o.ignore) for o in clip.objects(0)] == [(1, False), (None, True), (None, True)]
    assert [o.track_id for o in clip.objects(1)] == [7]
    assert "2 rows in 1 frame where" in clip.warnings[0]


def test_unknown_policy_is_a_programming_error():
    with pytest.raises(ValueError, match="duplicate_ids"):
        GroundTruthBuilder(3, None, duplicate_ids="keep")


def _manifest(tmp_path, policy: str | None):
    mot_folder(tmp_path / "data" / "seq", ROWS)
    path = tmp_path / "seq.yaml"
    path.write_text("manifest_version: 1\nid: seq\ndata_source: test rows\nformat: mot\npath: data/seq\n"
                    "projection: perspective\nexhaustive: true\nclass_map: {'1': pedestrian}\n"
                    + (f"duplicate_ids: {policy}\n" if policy else ""))
    return path


def test_manifest_option_reaches_the_reader_and_bad_values_are_refused(tmp_path):
    assert len(open_manifest(_manifest(tmp_path, "drop")).warnings) == 1
    with pytest.raises(OmnibenchError, match="duplicate_ids"):
        open_manifest(_manifest(tmp_path, "keep"))
    with pytest.raises(OmnibenchError, match="duplicate_ids: drop"):
        open_manifest(_manifest(tmp_path, None))


def test_inspect_and_evaluate_print_the_warning_and_the_notes_keep_it(tmp_path):
    manifest = _manifest(tmp_path, "drop")
    runner = CliRunner()
    res = runner.invoke(app, ["clips", "inspect", str(manifest)])
    assert res.exit_code == 0, res.output
    warnings = [line for line in res.stderr.splitlines() if line.startswith("warning: ")]
    assert len(warnings) == 1 and "duplicate_ids: drop: 4 rows in 2 frames" in warnings[0]
    assert "warning:" not in res.stdout
    pred = tmp_path / "pred.txt"
    pred.write_text("".join(f"{f},-1,{10 + f},10,8,20,1,-1,-1,-1\n" for f in (1, 2, 3)))
    out = tmp_path / "m.json"
    res = runner.invoke(app, ["evaluate", "--gt", str(manifest), "--pred", str(pred), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert sum(line.startswith("warning: ") and "duplicate_ids: drop" in line for line in res.stderr.splitlines()) == 1
    notes = json.loads(out.read_text())["methods"]["pred"]["notes"]
    assert sum(n.startswith("seq: ") and "duplicate_ids: drop: 4 rows in 2 frames" in n for n in notes) == 1
