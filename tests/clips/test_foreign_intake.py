"""Registering foreign footage without editing its files: frame ranges, sampled image sets, id keys, several
class-map pairs, formats listed from the reader registry, no assumed frame rate, camera options, one clip id and
1-based frame numbers in messages (docs/formats.md, "Frame ranges and sampled frames"; docs/fisheye.md).

Every case is built in ``tmp_path``: a short UA-DETRAC XML, PNG frames named ``frame1000.png``, ``frame1010.png``,
... and a COCO file whose tracks are under ``person_id``.
"""

from __future__ import annotations

import inspect
import json
from pathlib import Path

import pytest
import yaml

from omnibench.camera.seam import Box
from omnibench.cli import main
from omnibench.clips.loader import open_clip, open_manifest
from omnibench.clips.summary import describe, summarize
from omnibench.config import EvaluationSettings
from omnibench.evaluation.api import combine, evaluate_job
from tests.clips.clips_factory import write_images
from tests.evaluation.conftest import record

SIZE = (160, 90)


def cli(args: list[str], capsys) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as exit_:
        main(args)
        raise SystemExit(0)
    out = capsys.readouterr()
    return int(exit_.value.code or 0), out.out, out.err


def one_error(err: str) -> str:
    """The single ``error:`` line of a refused command (no traceback)."""
    lines = [line for line in err.splitlines() if line.startswith("error: ")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def detrac_xml(path: Path, frames: list[int], name: str = "MVI_1") -> Path:
    """A DETRAC sequence with one car per listed ``<frame num>`` (x grows with the frame)."""
    body = "".join(
        f'<frame density="1" num="{n}"><target_list><target id="1"><box left="{10 + n % 50}" top="30" width="20" '
        f'height="10"/><attribute truncation_ratio="0" vehicle_type="car"/></target></target_list></frame>'
        for n in frames)
    path.write_text(f'<?xml version="1.0"?><sequence name="{name}">{body}</sequence>')
    return path


def scored_counts(clip) -> tuple[int, int, int]:
    """(TP, FP, scored frames) of a detection on every scored car plus one false positive in every frame of the
    clip, with no warm-up."""
    dets = {i: [*(o.box for o in clip.objects(i) if not o.ignore), Box(120.0, 70.0, 8.0, 8.0)]
            for i in range(clip.info.num_frames)}
    rec = record(dets, SIZE)
    settings = EvaluationSettings(warmup_frames=0, bootstrap=0)
    job = evaluate_job(clip, rec.detection_table(), rec.track_table(), rec.timing_table(), image_size=SIZE,
                       periodic=False, settings=settings, pixel=None, detector_label="d")
    fp = combine([job], settings).methods["d"].sections["false_positives"]
    return fp.tp, fp.fp, job.frames[1] - job.frames[0]


# -- finding 1: frame ranges -------------------------------------------------------------------------------------


def test_detrac_longer_than_its_frames_registers_with_a_frame_range(tmp_path, capsys):
    write_images(tmp_path / "MVI_1", 9, SIZE, pattern="img%05d.jpg", first=1)
    xml = detrac_xml(tmp_path / "MVI_1.xml", list(range(1, 665)))
    code, _, err = cli(["clips", "add", str(xml), "--frames", str(tmp_path / "MVI_1"), "--out",
                        str(tmp_path / "m.yaml")], capsys)
    line = one_error(err)
    assert code == 2 and "frame num 10 is outside the image sequence (1..9)" in line and "--frame-range 1-9" in line
    assert not (tmp_path / "m.yaml").exists()
    code, out, err = cli(["clips", "add", str(xml), "--frames", str(tmp_path / "MVI_1"), "--frame-range", "1-9",
                          "--out", str(tmp_path / "m.yaml")], capsys)
    assert code == 0, err
    assert "scored 9 frames, 1-9" in out
    assert yaml.safe_load((tmp_path / "m.yaml").read_text())["frame_range"] == [1, 9]
    clip = open_manifest(tmp_path / "m.yaml")
    assert clip.info.num_frames == 9 and sorted(clip.ground_truth) == list(range(9))
    assert scored_counts(clip) == (9, 9, 9)


def test_a_frame_range_inside_the_frames_scores_only_it(tmp_path, capsys):
    write_images(tmp_path / "MVI_1", 9, SIZE, pattern="img%05d.jpg", first=1)
    xml = detrac_xml(tmp_path / "MVI_1.xml", list(range(1, 10)))
    code, _, err = cli(["clips", "add", str(xml), "--frames", str(tmp_path / "MVI_1"), "--frame-range", "3-5",
                        "--out", str(tmp_path / "m.yaml")], capsys)
    assert code == 0, err
    clip = open_manifest(tmp_path / "m.yaml")
    assert clip.info.scored_range == (2, 5) and sorted(clip.ground_truth) == [2, 3, 4]
    assert scored_counts(clip) == (3, 3, 3)
    assert any(line.startswith("scored      3 of 9 frames (frames 1-2, 6-9 are not scored)")
               for line in describe(clip, summarize(clip)))


@pytest.mark.parametrize("text, what", [("9-3", "FIRST <= LAST"), ("0-4", "FIRST <= LAST"), ("1..4", "FIRST-LAST")])
def test_a_bad_frame_range_is_one_line(tmp_path, capsys, text, what):
    write_images(tmp_path / "MVI_1", 9, SIZE, pattern="img%05d.jpg", first=1)
    xml = detrac_xml(tmp_path / "MVI_1.xml", [1, 2])
    code, _, err = cli(["clips", "add", str(xml), "--frames", str(tmp_path / "MVI_1"), "--frame-range", text,
                        "--out", str(tmp_path / "m.yaml")], capsys)
    assert code == 2 and one_error(err).startswith("error: --frame-range: ") and what in err
    code, _, err = cli(["clips", "add", str(xml), "--frames", str(tmp_path / "MVI_1"), "--frame-range", "1-12",
                        "--out", str(tmp_path / "m.yaml")], capsys)
    assert code == 2 and "frame range 1-12 ends past the 9 frames present" in one_error(err)
    assert not (tmp_path / "m.yaml").exists()


def test_frames_after_the_last_detrac_frame_are_not_scored(tmp_path, capsys):
    write_images(tmp_path / "MVI_1", 9, SIZE, pattern="img%05d.jpg", first=1)
    clip = open_clip(detrac_xml(tmp_path / "MVI_1.xml", [1, 2]))
    assert clip.info.num_frames == 9 and clip.info.scored_range == (0, 2)
    assert scored_counts(clip) == (2, 2, 2)  # frames 3-9 were scored as empty: 7 more false positives
    code, out, _ = cli(["clips", "inspect", str(tmp_path / "MVI_1.xml")], capsys)
    assert code == 0 and "scored      2 of 9 frames (frames 3-9 are not scored)" in out


def test_frames_after_the_last_row_of_a_bare_gt_txt_are_not_scored(tmp_path):
    write_images(tmp_path / "img1", 6, SIZE, pattern="%06d.png", first=1)
    (tmp_path / "gt.txt").write_text("1,1,10,20,30,15,1,1,1\n2,1,12,20,30,15,1,1,1\n")
    (tmp_path / "seqinfo.ini").write_text("[Sequence]\nname=s\nimDir=img1\nframeRate=10\nimWidth=160\nimHeight=90\n")
    assert open_clip(tmp_path / "gt.txt").info.scored_range == (0, 2)
    (tmp_path / "seqinfo.ini").write_text("[Sequence]\nname=s\nimDir=img1\nframeRate=10\nseqLength=6\n"
                                          "imWidth=160\nimHeight=90\n")
    assert open_clip(tmp_path / "gt.txt").info.scored_range == (0, 6)  # seqLength declares every frame


# -- finding 2: sampled image sets -------------------------------------------------------------------------------


def sampled_mot(root: Path, numbers: list[int]) -> Path:
    """``root/frames/frame1000.png ...`` and a MOT ``gt.txt`` with one box per image, numbered like the files."""
    folder = root / "frames"
    folder.mkdir(parents=True)
    write_images(folder, 1, SIZE, pattern="frame%d.png", first=numbers[0])
    for n in numbers[1:]:
        (folder / f"frame{n}.png").write_bytes((folder / f"frame{numbers[0]}.png").read_bytes())
    gt = root / "gt.txt"
    gt.write_text("".join(f"{n},1,{10 + k},20,30,15,1,1,1\n" for k, n in enumerate(numbers)))
    return gt


def test_a_sampled_image_set_registers_without_renaming(tmp_path, capsys):
    gt = sampled_mot(tmp_path, [1000, 1010, 1020, 1030])
    args = ["clips", "add", str(gt), "--frames", str(tmp_path / "frames"), "--fps", "1", "--class-map", "1=vehicle"]
    code, _, err = cli([*args, "--out", str(tmp_path / "m.yaml")], capsys)
    line = one_error(err)
    assert code == 2 and "frame1001.png" in line and "numbers jump from 1000 to 1010" in line
    assert "--frame-step 10" in line and "missing frame 1 " not in line
    code, out, err = cli([*args, "--frame-step", "10", "--out", str(tmp_path / "m.yaml")], capsys)
    assert code == 0, err
    clip = open_manifest(tmp_path / "m.yaml")
    assert clip.info.num_frames == 4 and clip.info.scored_range == (0, 4)
    assert [clip.objects(i)[0].box.x for i in range(4)] == [10.0, 11.0, 12.0, 13.0]
    assert yaml.safe_load((tmp_path / "m.yaml").read_text())["frame_step"] == 10


def test_a_sampled_set_with_a_gap_names_the_missing_file(tmp_path, capsys):
    gt = sampled_mot(tmp_path, [1000, 1010, 1030])
    code, _, err = cli(["clips", "add", str(gt), "--frames", str(tmp_path / "frames"), "--fps", "1", "--frame-step",
                        "10", "--class-map", "1=vehicle", "--out", str(tmp_path / "m.yaml")], capsys)
    assert code == 2 and "frame1020.png" in one_error(err) and "not by the frame step 10" in err
    code, _, err = cli(["clips", "add", str(gt), "--frames", str(tmp_path / "frames"), "--fps", "1",
                        "--frame-numbers", "names", "--class-map", "1=vehicle", "--out", str(tmp_path / "m.yaml")],
                       capsys)
    assert code == 0, err
    assert yaml.safe_load((tmp_path / "m.yaml").read_text())["frame_numbers"] == "names"
    assert open_manifest(tmp_path / "m.yaml").info.num_frames == 3


def test_rows_of_frames_without_an_image_are_counted_in_a_warning(tmp_path, capsys):
    gt = sampled_mot(tmp_path, [1000, 1010])
    gt.write_text(gt.read_text() + "1005,1,15,20,30,15,1,1,1\n")
    code, _, err = cli(["clips", "add", str(gt), "--frames", str(tmp_path / "frames"), "--fps", "1", "--frame-step",
                        "10", "--class-map", "1=vehicle", "--out", str(tmp_path / "m.yaml")], capsys)
    assert code == 0, err
    assert "warning: " in err and "1 annotation row of frames without an image were not read" in err
    assert "first: frame 1005" in err


def test_a_sampled_coco_set_registers(tmp_path, capsys):
    write_images(tmp_path / "img", 1, SIZE, pattern="frame%d.png", first=1000)
    (tmp_path / "img" / "frame1010.png").write_bytes((tmp_path / "img" / "frame1000.png").read_bytes())
    doc = {"images": [{"id": k, "file_name": f"frame{n}.png", "width": SIZE[0], "height": SIZE[1]}
                      for k, n in enumerate((1000, 1010))],
           "annotations": [], "categories": [{"id": 1, "name": "car"}]}
    (tmp_path / "c.json").write_text(json.dumps(doc))
    base = ["clips", "add", str(tmp_path / "c.json"), "--frames", str(tmp_path / "img"), "--fps", "1"]
    code, _, err = cli([*base, "--out", str(tmp_path / "m.yaml")], capsys)
    assert code == 2 and "--frame-step 10" in one_error(err)
    code, _, err = cli([*base, "--frame-step", "10", "--out", str(tmp_path / "m.yaml")], capsys)
    assert code == 0, err


# -- finding 3: id keys ------------------------------------------------------------------------------------------


def person_id_coco(root: Path) -> Path:
    write_images(root / "img", 4, SIZE)
    doc = {"images": [{"id": i, "file_name": f"{i:06d}.png", "width": SIZE[0], "height": SIZE[1]} for i in range(4)],
           "annotations": [{"id": 10 * i + p, "image_id": i, "category_id": 1, "person_id": p,
                            "bbox": [10 + 40 * p + i, 20, 10, 30]} for i in range(4) for p in (1, 2)],
           "categories": [{"id": 1, "name": "person"}]}
    (root / "c.json").write_text(json.dumps(doc))
    return root / "c.json"


def test_coco_tracks_under_person_id_are_read_with_id_key(tmp_path, capsys):
    path = person_id_coco(tmp_path)
    base = ["clips", "add", str(path), "--frames", str(tmp_path / "img"), "--fps", "5"]
    code, out, err = cli([*base, "--out", str(tmp_path / "a.yaml")], capsys)
    assert code == 0, err
    hints = [line for line in err.splitlines() if "person_id" in line]
    assert len(hints) == 1 and hints[0].startswith("warning: ") and "--id-key person_id" in hints[0]
    assert not open_manifest(tmp_path / "a.yaml").info.has_track_ids
    code, out, err = cli([*base, "--id-key", "person_id", "--out", str(tmp_path / "b.yaml")], capsys)
    assert code == 0 and "person_id" not in err, err
    clip = open_manifest(tmp_path / "b.yaml")
    assert clip.info.has_track_ids and summarize(clip).tracks == {"pedestrian": 2}
    assert sorted(o.track_id for o in clip.objects(3)) == [1, 2]
    code, _, err = cli([*base, "--id-key", "pid", "--out", str(tmp_path / "c.yaml")], capsys)
    assert code == 2 and "no annotation has the id key 'pid'" in one_error(err) and "person_id" in err


# -- finding 4: several class-map pairs --------------------------------------------------------------------------


def test_class_map_takes_several_pairs_after_one_flag(tmp_path, capsys):
    write_images(tmp_path / "img", 2, SIZE)
    doc = {"images": [{"id": i, "file_name": f"{i:06d}.png", "width": SIZE[0], "height": SIZE[1]} for i in range(2)],
           "annotations": [{"id": 1, "image_id": 0, "category_id": 1, "bbox": [1, 2, 10, 10]},
                           {"id": 2, "image_id": 1, "category_id": 2, "bbox": [1, 2, 10, 10]}],
           "categories": [{"id": 1, "name": "lorry"}, {"id": 2, "name": "walker"}]}
    (tmp_path / "c.json").write_text(json.dumps(doc))
    code, _, err = cli(["clips", "add", str(tmp_path / "c.json"), "--frames", str(tmp_path / "img"), "--fps", "5",
                        "--class-map", "lorry=vehicle", "walker=pedestrian", "--out", str(tmp_path / "m.yaml")], capsys)
    assert code == 0, err
    assert yaml.safe_load((tmp_path / "m.yaml").read_text())["class_map"] == {"lorry": "vehicle",
                                                                             "walker": "pedestrian"}
    assert summarize(open_manifest(tmp_path / "m.yaml")).instances == {"vehicle": 1, "pedestrian": 1}
    code, _, err = cli(["clips", "add", str(tmp_path / "c.json"), "--frames", str(tmp_path / "img"), "--fps", "5",
                        "--class-map", "lorry=vehicle", "stray", "--out", str(tmp_path / "n.yaml")], capsys)
    assert code == 2 and "unexpected extra argument" in one_error(err)


# -- finding 6: no assumed frame rate; one matching default ------------------------------------------------------


def test_an_image_folder_without_a_frame_rate_is_refused_naming_fps(tmp_path, capsys):
    path = person_id_coco(tmp_path)
    code, _, err = cli(["clips", "add", str(path), "--frames", str(tmp_path / "img"), "--out",
                        str(tmp_path / "m.yaml")], capsys)
    assert code == 2 and "--fps" in one_error(err) and not (tmp_path / "m.yaml").exists()


def test_run_and_evaluate_share_one_matching_default():
    from omnibench.cli.evaluate import evaluate
    from omnibench.evaluation.choices import DEFAULT_MATCHING

    default = inspect.signature(evaluate).parameters["matching"].default
    assert DEFAULT_MATCHING == "centre_in_box" == EvaluationSettings().matching == default


# -- finding 7: camera options -----------------------------------------------------------------------------------


def test_camera_options_write_a_checked_fisheye_block(tmp_path, capsys):
    path = person_id_coco(tmp_path)
    base = ["clips", "add", str(path), "--frames", str(tmp_path / "img"), "--fps", "5"]
    code, _, err = cli([*base, "--height", "8", "--lens", "equisolid", "--fov", "180", "--tilt", "10",
                        "--out", str(tmp_path / "m.yaml")], capsys)
    assert code == 0, err
    camera = yaml.safe_load((tmp_path / "m.yaml").read_text())["camera"]
    assert camera == {"height_m": 8.0, "fisheye": {"model": "equisolid", "theta_max_deg": 90.0, "tilt_deg": 10.0}}
    clip = open_manifest(tmp_path / "m.yaml")
    assert all(o.distance_m is not None for objs in clip.ground_truth.values() for o in objs)
    code, _, err = cli([*base, "--lens", "fishy", "--out", str(tmp_path / "n.yaml")], capsys)
    assert code == 2 and "camera.fisheye" in one_error(err) and not (tmp_path / "n.yaml").exists()
    (tmp_path / "cam.yaml").write_text("camera:\n  height_m: 3\n  perspective: {focal_px: 200, tilt_deg: 12}\n")
    code, _, err = cli([*base, "--camera", str(tmp_path / "cam.yaml"), "--tilt", "15", "--out",
                        str(tmp_path / "p.yaml")], capsys)
    assert code == 0, err
    assert yaml.safe_load((tmp_path / "p.yaml").read_text())["camera"] == {
        "height_m": 3, "perspective": {"focal_px": 200, "tilt_deg": 15.0}}
    code, _, err = cli([*base, "--projection", "equirect", "--lens", "equidistant", "--out",
                        str(tmp_path / "q.yaml")], capsys)
    assert code == 2 and one_error(err).startswith("error: --lens: ")


# -- finding 9: one clip id --------------------------------------------------------------------------------------


def test_run_names_a_manifest_clip_by_its_id(tmp_path, capsys):
    from omnibench.config import load_config
    from omnibench.runner.plan import clip_refs

    path = person_id_coco(tmp_path)
    code, _, err = cli(["clips", "add", str(path), "--frames", str(tmp_path / "img"), "--fps", "5", "--id", "street",
                        "--out", str(tmp_path / "street-manifest.yaml")], capsys)
    assert code == 0, err
    (tmp_path / "c.yaml").write_text("clips:\n  - manifest: street-manifest.yaml\ndetectors:\n  - name: proposed\n")
    refs = clip_refs(load_config(tmp_path / "c.yaml"))
    assert [r.clip_id for r in refs] == ["street"] == [open_manifest(tmp_path / "street-manifest.yaml").info.clip_id]


# -- finding 12: 1-based frame numbers ---------------------------------------------------------------------------


def test_duplicate_id_errors_count_frames_from_one(tmp_path, capsys):
    write_images(tmp_path / "img", 4, SIZE)
    doc = {"images": [{"id": i, "file_name": f"{i:06d}.png", "width": SIZE[0], "height": SIZE[1]} for i in range(4)],
           "annotations": [{"id": k, "image_id": 3, "category_id": 1, "track_id": 5, "bbox": [10 + 30 * k, 20, 10, 30]}
                           for k in range(2)],
           "categories": [{"id": 1, "name": "person"}]}
    (tmp_path / "c.json").write_text(json.dumps(doc))
    code, _, err = cli(["clips", "inspect", str(tmp_path / "c.json")], capsys)
    line = one_error(err)
    assert code == 2 and "(frame 4)" in line and "duplicate track id 5 in frame 4 " in line


def test_evaluate_matches_by_centre_in_box_unless_told(tmp_path, capsys):
    gt = tmp_path / "gt.txt"
    gt.write_text("".join(f"{f},1,10,10,40,40,1,1,1\n" for f in (1, 2)))
    pred = tmp_path / "p.txt"  # centre inside the box, IoU 0.16
    pred.write_text("".join(f"{f},1,20,20,16,16,1,-1,-1,-1\n" for f in (1, 2)))
    base = ["evaluate", "--gt", str(gt), "--pred", str(pred), "--size", "160x90", "--fps", "10"]
    code, out, err = cli(base, capsys)
    assert code == 0, err
    assert "recall 100.0% (2/2 instances)" in out
    code, out, err = cli([*base, "--matching", "iou"], capsys)
    assert code == 0 and "recall 0.0% (0/2 instances)" in out, err
