"""YOLO and Pascal VOC readers and writers: read, convert both ways, evaluate, manifests (``docs/formats.md``)."""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

import pytest
from typer.testing import CliRunner

from omnibench.cli import app, main
from omnibench.clips.convert import convert_clip
from omnibench.clips.formats.native import read_native
from omnibench.clips.formats.voc import read_voc
from omnibench.clips.formats.yolo import read_yolo
from omnibench.clips.loader import detect_format, open_clip, open_manifest
from omnibench.errors import OmnibenchError
from tests.clips.clips_factory import outside_allowed, write_images

SIZE = (320, 240)
FRAMES = 10
#: per frame: (label, x, y, w, h) in pixels; the cyclist moves right
OBJECTS = [[("car", 20, 100, 60, 30), ("person", 150 + 0 * i, 60, 12, 36), ("bicycle", 200 + 5 * i, 150, 24, 20)]
           for i in range(FRAMES)]


def counts(clip) -> Counter:
    return Counter(o.cls for objs in clip.ground_truth.values() for o in objs)


def yolo_folder(root: Path, names: str = "classes") -> Path:
    write_images(root / "images", FRAMES, SIZE)
    index = {"car": 0, "person": 1, "bicycle": 2}
    if names == "classes":
        (root / "classes.txt").write_text("car\nperson\nbicycle\n")
    else:
        (root / "data.yaml").write_text("names: {0: car, 1: person, 2: bicycle}\n")
    (root / "labels").mkdir()
    for i, objs in enumerate(OBJECTS):
        lines = [f"{index[n]} {(x + w / 2) / SIZE[0]} {(y + h / 2) / SIZE[1]} {w / SIZE[0]} {h / SIZE[1]}"
                 for n, x, y, w, h in objs]
        (root / "labels" / f"{i:06d}.txt").write_text("\n".join(lines) + "\n")
    return root


def voc_folder(root: Path) -> Path:
    write_images(root / "JPEGImages", FRAMES, SIZE)
    (root / "Annotations").mkdir()
    for i, objs in enumerate(OBJECTS):
        body = "".join(
            f"<object><name>{n}</name><truncated>{int(n == 'car')}</truncated><difficult>{int(n == 'person' and i == 0)}"
            f"</difficult><bndbox><xmin>{x + 1}</xmin><ymin>{y + 1}</ymin><xmax>{x + w}</xmax><ymax>{y + h}</ymax>"
            "</bndbox></object>\n" for n, x, y, w, h in objs)
        (root / "Annotations" / f"{i:06d}.xml").write_text(
            f"<annotation>\n<filename>{i:06d}.png</filename>\n<size><width>{SIZE[0]}</width><height>{SIZE[1]}"
            f"</height><depth>3</depth></size>\n{body}</annotation>\n")
    return root


@pytest.mark.parametrize("names", ["classes", "data.yaml"])
def test_yolo_reads_normalised_boxes_with_the_image_size(tmp_path, names):
    clip = open_clip(yolo_folder(tmp_path / "y", names))
    assert detect_format(tmp_path / "y") == "yolo"
    assert clip.info.num_frames == FRAMES and clip.info.frame_size == SIZE and not clip.info.has_track_ids
    assert counts(clip) == {"vehicle": FRAMES, "pedestrian": FRAMES, "cyclist": FRAMES}
    cyclist = clip.ground_truth[4][2].box
    assert cyclist.as_tuple() == pytest.approx((220.0, 150.0, 24.0, 20.0))


def test_voc_reads_one_based_inclusive_boxes_difficult_and_truncated(tmp_path):
    clip = open_clip(voc_folder(tmp_path / "v"))
    assert detect_format(tmp_path / "v") == "voc"
    assert counts(clip) == {"vehicle": FRAMES, "pedestrian": FRAMES, "cyclist": FRAMES}
    car, person, _ = clip.ground_truth[0]
    assert car.box.as_tuple() == (20.0, 100.0, 60.0, 30.0) and car.visibility == 0.5
    assert person.ignore and not clip.ground_truth[1][1].ignore


@pytest.mark.parametrize("fmt", ["yolo", "voc"])
def test_convert_to_native_and_back_keeps_every_count(tmp_path, fmt):
    src = yolo_folder(tmp_path / "src") if fmt == "yolo" else voc_folder(tmp_path / "src")
    clip = open_clip(src)
    native = convert_clip(clip, tmp_path / "native", "native")
    middle = read_native(native, outside_allowed())  # converted files name the frames of src/
    assert counts(middle) == counts(clip)
    back_dir = convert_clip(middle, tmp_path / "back", fmt)
    assert back_dir.exists()
    back = open_clip(tmp_path / "back", allow_outside=True)
    assert counts(back) == counts(clip) and back.info.num_frames == FRAMES
    for f in clip.ground_truth:
        for a, b in zip(clip.ground_truth[f], back.ground_truth[f], strict=True):
            assert a.box.as_tuple() == pytest.approx(b.box.as_tuple(), abs=1e-3)
            assert a.cls == b.cls
            if fmt == "voc":  # YOLO holds boxes and classes only
                assert (a.ignore, a.visibility) == (b.ignore, b.visibility)


def test_cli_convert_between_yolo_and_voc_and_inspect(tmp_path):
    yolo_folder(tmp_path / "y")
    runner = CliRunner()
    res = runner.invoke(app, ["clips", "convert", str(tmp_path / "y"), str(tmp_path / "v"), "--to", "voc"])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["clips", "inspect", str(tmp_path / "v"), "--allow-outside"])  # the images are in y/
    assert res.exit_code == 0, res.output
    assert "frames      10" in res.output and "320x240" in res.output and "cyclist" in res.output


def _pred_file(path: Path, clip, drop_cyclist_frames: range, fp_frames: range) -> Path:
    rows = []
    for f in range(FRAMES):
        for o in clip.ground_truth[f]:
            if o.cls == "cyclist" and f in drop_cyclist_frames:
                continue
            b = o.box
            rows.append(f"{f + 1},-1,{b.x + 1.0},{b.y},{b.w},{b.h},0.9,-1,-1,-1")
        if f in fp_frames:
            rows.append(f"{f + 1},-1,280,10,20,20,0.5,-1,-1,-1")  # nothing is there
    path.write_text("\n".join(rows) + "\n")
    return path


@pytest.mark.parametrize("fmt", ["yolo", "voc"])
def test_evaluate_a_perturbed_copy_gives_the_analytic_recall_and_fp(tmp_path, fmt):
    src = yolo_folder(tmp_path / "src") if fmt == "yolo" else voc_folder(tmp_path / "src")
    clip = open_clip(src)
    pred = _pred_file(tmp_path / "pred.txt", clip, range(0, 4), range(0, FRAMES, 2))
    res = CliRunner().invoke(app, ["evaluate", "--gt", str(src), "--pred", str(pred), "-o", str(tmp_path / "m.json")])
    assert res.exit_code == 0, res.output
    ignored = 1 if fmt == "voc" else 0  # the difficult pedestrian of frame 0 is neither a miss nor a match
    instances = 3 * FRAMES - ignored
    assert f"({instances - 4}/{instances} instances)" in res.output
    assert "(5 FP on no object, " in res.output
    assert (tmp_path / "m.json").is_file()


def test_manifest_with_a_fisheye_camera_fills_distances_and_allows_unlabelled_frames(tmp_path, monkeypatch):
    data = yolo_folder(tmp_path / "data" / "cam")
    (data / "labels" / "000009.txt").unlink()
    manifest = tmp_path / "cam.yaml"
    manifest.write_text(
        "manifest_version: 1\nid: cam\ndata_source: test data\nformat: yolo\npath: ${TEST_ROOT}/cam\n"
        "projection: perspective\nexhaustive: true\nunlabelled_frames: empty\n"
        "camera: {height_m: 6.0, fisheye: {radius_px: 120.0}}\n"
        "class_map: {car: vehicle, person: pedestrian, bicycle: cyclist}\n")
    monkeypatch.setenv("TEST_ROOT", str(tmp_path / "data"))
    clip = open_manifest(manifest)
    assert 9 not in clip.ground_truth and counts(clip)["vehicle"] == FRAMES - 1
    car = clip.ground_truth[0][0]
    # straight down, equidistant, rim 90 deg at 120 px around (159.5, 119.5): the line from the centre
    # (edge coordinates (160, 120)) to the car's box centre (50, 115) enters the box at (80, 120 - 40/11),
    # 80.08 px from the centre: theta = 60.06 deg, d = h tan theta
    r = math.hypot(80.0, 40.0 / 11.0)
    assert car.distance_m == pytest.approx(6.0 * math.tan(math.radians(90.0 * r / 120.0)), rel=1e-9)
    res = CliRunner().invoke(app, ["clips", "inspect", str(manifest)])
    assert res.exit_code == 0, res.output
    assert "fisheye radius_px 120.0" in res.output and "distance    unknown" not in res.output
    (manifest).write_text(manifest.read_text().replace("unlabelled_frames: empty\n", ""))
    with pytest.raises(OmnibenchError, match="label file missing for frame 10 "):
        open_manifest(manifest)


@pytest.mark.parametrize(("line", "what"), [
    ("0 0.5 0.5 0.1", "5 fields"), ("x 0.5 0.5 0.1 0.1", "integer"), ("7 0.5 0.5 0.1 0.1", "class index 7"),
    ("0 0.5 0.5 -0.1 0.1", "negative"), ("0 5.5 5.5 0.1 0.1", "entirely outside")])
def test_bad_yolo_lines_name_file_and_line(tmp_path, line, what):
    root = yolo_folder(tmp_path / "y")
    (root / "labels" / "000003.txt").write_text("0 0.5 0.5 0.1 0.1\n" + line + "\n")
    with pytest.raises(OmnibenchError, match=what) as exc:
        read_yolo(root)
    assert exc.value.where.endswith("000003.txt:2")


def test_yolo_label_file_of_no_image_and_cli_exit_2(tmp_path, capsys):
    root = yolo_folder(tmp_path / "y")
    (root / "labels" / "000099.txt").write_text("")
    with pytest.raises(SystemExit) as exc:
        main(["clips", "inspect", str(root)])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {root / 'labels' / '000099.txt'}: label file of no frame")


@pytest.mark.parametrize(("old", "new", "what"), [
    ("<xmin>21</xmin>", "<xmin>2x</xmin>", "must be a number"),
    ("<name>car</name>", "<name>tram</name>", "unknown class label 'tram'"),
    (f"<width>{SIZE[0]}</width>", "<width>640</width>", "differs from the frames"),
    ("<difficult>0</difficult>", "<difficult>yes</difficult>", "0 or 1"),
    ("<annotation>", '<!DOCTYPE a [<!ENTITY x "y">]><annotation>', "DOCTYPE"),
])
def test_bad_voc_files_name_file_and_line(tmp_path, old, new, what):
    root = voc_folder(tmp_path / "v")
    xml = root / "Annotations" / "000002.xml"
    xml.write_text(xml.read_text().replace(old, new, 1))
    with pytest.raises(OmnibenchError, match=what) as exc:
        read_voc(root)
    assert str(xml) in exc.value.where and ":" in exc.value.where.replace(str(xml), "", 1)


def test_evaluate_bins_detection_rate_by_fisheye_ground_distance(tmp_path):
    import json

    yolo_folder(tmp_path / "cam")
    manifest = tmp_path / "cam.yaml"
    manifest.write_text(
        "manifest_version: 1\nid: cam\ndata_source: test data\nformat: yolo\npath: cam\nprojection: perspective\n"
        "exhaustive: true\ncamera: {height_m: 6.0, fisheye: {radius_px: 160.0, model: equisolid}}\n"
        "class_map: {car: vehicle, person: pedestrian, bicycle: cyclist}\n")
    clip = open_manifest(manifest)
    pred = _pred_file(tmp_path / "pred.txt", clip, range(0, 4), range(0))
    res = CliRunner().invoke(app, ["evaluate", "--gt", str(manifest), "--pred", str(pred), "-o", str(tmp_path / "m.json")])
    assert res.exit_code == 0, res.output
    rates = json.loads((tmp_path / "m.json").read_text())["methods"]["pred"]["detection_rate"]["all"]
    bins = {k: v["frame"]["total"] for k, v in rates.items() if k != "all"}  # instances (no ids: no objects)
    expected = Counter(f"{5 * int(o.distance_m // 5)}-{5 * int(o.distance_m // 5) + 5}"
                       for objs in clip.ground_truth.values() for o in objs)
    assert bins == dict(expected) and sum(bins.values()) == 3 * FRAMES


def test_evaluate_tracks_on_a_clip_without_ids_says_what_it_skipped(tmp_path):
    """YOLO has no track ids: the position error is scored, identity metrics and object-level rates are not."""
    src = yolo_folder(tmp_path / "src")
    clip = open_clip(src)
    rows = [f"{f + 1},{k + 1},{o.box.x + 1.0},{o.box.y},{o.box.w},{o.box.h},0.9,-1,-1,-1"
            for f in range(FRAMES) for k, o in enumerate(clip.ground_truth[f])]
    pred = tmp_path / "trk.txt"
    pred.write_text("\n".join(rows) + "\n")
    res = CliRunner().invoke(app, ["evaluate", "--gt", str(src), "--pred", str(pred), "--warmup", "2",
                                   "-o", str(tmp_path / "m.json")])
    assert res.exit_code == 0, res.output
    lines = res.output.splitlines()
    # every box is one pixel right of its ground truth: 1 px over the 3 x 8 scored track boxes
    assert "  position error 1.00 px over 24 matched track boxes" in lines
    assert not any(line.startswith(("  MOTA", "  tracking_scope")) for line in lines)
    notes = [line for line in lines if line.startswith("  note: ")]
    assert any("src: tracking: ground truth has no track identities" in n for n in notes)
    assert any("object-level detection rate not reported" in n for n in notes)
    assert "  note: src: tracking: mean |p_pred - p_det| not computed: a MOTChallenge result file carries no " \
           "predicted positions" in lines
    assert "  note: src: 6 predictions in frames outside the scored frames 3..10 (1-based; warm-up and the " \
           "annotation's evaluated range) not scored" in lines
    # 10 frames at 30 fps, 8 scored: one 1 s block of frames, too few units for an interval
    assert "  detection rate all: 100.0 % (n = 1 frame block) frame-level, no object level (no track ids)" in lines
