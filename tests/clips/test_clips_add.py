"""``omnibench clips add``: a manifest for a foreign clip that ``run`` accepts (``docs/formats.md``)."""

from __future__ import annotations

import json

import pytest
import yaml

from omnibench.camera.seam import Box
from omnibench.cli import main
from omnibench.clips.formats.coco import write_coco
from omnibench.clips.loader import open_manifest
from omnibench.clips.model import ClipInfo, GroundTruthObject
from tests.clips.clips_factory import write_images, write_video

SIZE = (96, 64)
FRAMES = 12


def coco_clip(root):
    """JPEGs in ``root/jpgs`` and a COCO file naming them in ``root/ann/instances.json`` (label ``car``)."""
    write_images(root / "jpgs", FRAMES, SIZE, pattern="frame_%d.jpg", first=1)
    info = ClipInfo("street", 10.0, SIZE, FRAMES, "perspective")
    gt = {f: (GroundTruthObject(1, "vehicle", Box(10 + 2 * f, 20, 16, 10)),) for f in range(FRAMES)}
    path = write_coco(root / "ann" / "instances.json", info, gt, image_files=[f"frame_{f + 1}.jpg" for f in range(FRAMES)])
    doc = json.loads(path.read_text())
    doc["categories"] = [{"id": c["id"], "name": "car"} for c in doc["categories"]]
    doc.pop("info", None)  # a foreign file: no frame rate recorded
    path.write_text(json.dumps(doc))
    return path


def mot_clip(root):
    """A video ``root/clip.mkv`` and a bare MOT ground-truth file ``root/labels/gt.txt`` (two pedestrians)."""
    (root / "labels").mkdir(parents=True)
    write_video(root / "clip.mkv", FRAMES, SIZE, fps=12.5)
    rows = [f"{f + 1},{k},{8 + 3 * f + 40 * (k - 1)},{10},{8},{20},1,1,1" for f in range(FRAMES) for k in (1, 2)]
    (root / "labels" / "gt.txt").write_text("\n".join(rows) + "\n")
    return root / "labels" / "gt.txt"


def cli(args, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(args)
        raise SystemExit(0)
    out = capsys.readouterr()
    return exit_.value.code, out.out, out.err


def test_add_writes_manifests_for_coco_jpegs_and_mot_video_that_run_accepts(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("OMNIBENCH_DATA", raising=False)
    coco = coco_clip(tmp_path / "coco")
    code, out, err = cli(["clips", "add", str(coco), "--frames", str(tmp_path / "coco" / "jpgs"), "--fps", "10",
                          "--class-map", "car=vehicle", "--id", "street", "--out", str(tmp_path / "m" / "street.yaml")],
                         capsys)
    assert code == 0, err
    assert out.strip() == f"{tmp_path / 'm' / 'street.yaml'}: clip street (12 frames 96x64 at 10 fps; scored 12 frames, 1-12)"
    mot = mot_clip(tmp_path / "mot")
    code, _, err = cli(["clips", "add", str(mot), "--frames", str(tmp_path / "mot" / "clip.mkv"),
                        "--out", str(tmp_path / "m" / "walkers.yaml"), "--id", "walkers"], capsys)
    assert code == 0, err

    manifest = yaml.safe_load((tmp_path / "m" / "street.yaml").read_text())
    assert (manifest["format"], manifest["path"], manifest["annotation"], manifest["frames"], manifest["fps"],
            manifest["class_map"], manifest["frame_size"]) == ("coco", "../coco/ann", "instances.json", "../jpgs", 10.0,
                                                               {"car": "vehicle"}, [96, 64])
    street, walkers = open_manifest(tmp_path / "m" / "street.yaml"), open_manifest(tmp_path / "m" / "walkers.yaml")
    assert (street.info.num_frames, street.info.fps, street.objects(3)[0].box.as_tuple()) == (FRAMES, 10.0,
                                                                                            (16.0, 20.0, 16.0, 10.0))
    assert (walkers.info.clip_id, walkers.info.fps, walkers.info.has_track_ids) == ("walkers", 12.5, True)
    assert sorted(o.track_id for o in walkers.objects(0)) == [1, 2]

    config = tmp_path / "run.yaml"
    config.write_text(f"""
name: added
clips:
  - manifest: m/street.yaml
  - manifest: m/walkers.yaml
detectors:
  - name: mog2
trackers:
  - name: paper_kalman
    detectors: [mog2]
evaluation:
  bootstrap: 0
  warmup_frames: 2
report:
  formats: []
output:
  runs_dir: {tmp_path / 'runs'}
""")
    code, _, err = cli(["run", str(config), "--quiet", "--run-dir", str(tmp_path / "runs" / "added")], capsys)
    assert code == 0, err
    metrics = json.loads((tmp_path / "runs" / "added" / "metrics.json").read_text())
    assert sorted(metrics["methods"]["mog2"]["clips"]) == ["street", "walkers"]

    pred = tmp_path / "pred.txt"  # the ground truth itself as a tracker result: perfect tracking
    pred.write_text("".join(line.rsplit(",", 3)[0] + ",1,-1,-1,-1\n"
                            for line in (tmp_path / "mot" / "labels" / "gt.txt").read_text().splitlines()))
    code, _, err = cli(["evaluate", "--gt", str(tmp_path / "m" / "walkers.yaml"), "--pred", str(pred), "-o",
                        str(tmp_path / "eval.json")], capsys)
    assert code == 0, err
    scored = json.loads((tmp_path / "eval.json").read_text())["methods"]["pred+tracks"]["tracking"]["clear"]
    assert (scored["mota"], scored["gt"]) == (1.0, 2 * FRAMES)


def test_add_refuses_frames_that_do_not_match_the_annotation(tmp_path, capsys):
    mot = mot_clip(tmp_path)
    write_video(tmp_path / "short.mkv", FRAMES - 2, SIZE)
    code, _, err = cli(["clips", "add", str(mot), "--frames", str(tmp_path / "short.mkv"), "--out",
                        str(tmp_path / "m.yaml")], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert err.startswith("error: ") and "frame" in err and "outside the clip" in err
    assert not (tmp_path / "m.yaml").exists()


@pytest.mark.parametrize(("args", "what"), [
    (["--class-map", "car"], "error: --class-map: expected LABEL=CLASS, got 'car'"),
    (["--class-map", "car=tram"], "error: --class-map.car: 'tram' is not a canonical class"),
    (["--projection", "fisheye"], "error: --projection: 'fisheye' is not perspective, equirect or dual_fisheye"),
    (["--duplicate-ids", "keep"], "error: --duplicate-ids: 'keep' is not error or drop"),
])
def test_add_bad_options_give_one_error_line(tmp_path, capsys, args, what):
    mot = mot_clip(tmp_path)
    code, _, err = cli(["clips", "add", str(mot), "--frames", str(tmp_path / "clip.mkv"), "--out",
                        str(tmp_path / "m.yaml"), *args], capsys)
    assert code == 2 and err.strip().startswith(what) and len(err.strip().splitlines()) == 1


def test_add_writes_paths_under_the_data_root_through_the_variable(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("OMNIBENCH_DATA", str(tmp_path / "data"))
    mot = mot_clip(tmp_path / "data" / "mot")
    code, _, err = cli(["clips", "add", str(mot), "--frames", str(tmp_path / "data" / "mot" / "clip.mkv"),
                        "--out", str(tmp_path / "manifests" / "m.yaml")], capsys)
    assert code == 0, err
    manifest = yaml.safe_load((tmp_path / "manifests" / "m.yaml").read_text())
    assert (manifest["path"], manifest["frames"]) == ("${OMNIBENCH_DATA}/mot/labels", "../clip.mkv")
    assert open_manifest(tmp_path / "manifests" / "m.yaml").info.num_frames == FRAMES


def test_add_with_a_duplicated_id_refuses_then_drops_with_a_warning(tmp_path, capsys):
    mot = mot_clip(tmp_path)
    with mot.open("a") as f:
        f.write("3,2,70,40,8,20,1,1,1\n")  # id 2 a second time in frame 3
    args = ["clips", "add", str(mot), "--frames", str(tmp_path / "clip.mkv"), "--out", str(tmp_path / "m.yaml")]
    code, _, err = cli(args, capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "clips add --duplicate-ids drop" in err
    code, _, err = cli([*args, "--duplicate-ids", "drop"], capsys)
    assert code == 0, err
    assert err.startswith("warning: ") and "duplicate_ids: drop: 2 rows in 1 frame" in err
    assert yaml.safe_load((tmp_path / "m.yaml").read_text())["duplicate_ids"] == "drop"
    assert len(open_manifest(tmp_path / "m.yaml").warnings) == 1
