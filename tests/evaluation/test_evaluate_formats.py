"""``omnibench evaluate --size`` reads every annotation format without its frames.

A crafted clip (two tracks over 8 frames, a car and a wheelchair: omnibench's own MOT class code 14) is written
with each of omnibench's writers, or by hand for UA-DETRAC, with no frame next to it; a result file holding the
ground-truth boxes scores every instance.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from omnibench.camera.seam import Box
from omnibench.cli import main
from omnibench.clips.formats.coco import write_coco
from omnibench.clips.formats.cvat import write_cvat
from omnibench.clips.formats.mot import write_mot
from omnibench.clips.formats.native import write_native
from omnibench.clips.formats.voc import write_voc
from omnibench.clips.formats.yolo import write_yolo
from omnibench.clips.model import ClipInfo, GroundTruthObject
from omnibench.evaluation.results import RunEvaluation

W, H, N = 200, 100, 8
INFO = ClipInfo(clip_id="crafted", fps=10.0, frame_size=(W, H), num_frames=N, projection="perspective",
                exhaustive=True, has_track_ids=True)


def boxes(frame: int) -> tuple[Box, Box]:
    return Box(10.0 + 5 * frame, 20.0, 30.0, 20.0), Box(150.0 - 4 * frame, 50.0, 12.0, 30.0)


GT = {f: (GroundTruthObject(1, "vehicle", boxes(f)[0]), GroundTruthObject(2, "wheelchair", boxes(f)[1]))
      for f in range(N)}
ANONYMOUS = {f: tuple(GroundTruthObject(None, o.cls, o.box) for o in objs) for f, objs in GT.items()}


def images(tmp_path: Path) -> list[Path]:
    return [tmp_path / "images" / f"frame{f:04d}.jpg" for f in range(N)]  # never written


def detrac_xml(path: Path) -> Path:
    frames = []
    for f in range(N):
        car, chair = boxes(f)
        frames.append(f'<frame num="{f + 1}"><target_list>'
                      f'<target id="1"><box left="{car.x}" top="{car.y}" width="{car.w}" height="{car.h}"/>'
                      '<attribute vehicle_type="car"/></target>'
                      f'<target id="2"><box left="{chair.x}" top="{chair.y}" width="{chair.w}" height="{chair.h}"/>'
                      '<attribute vehicle_type="bus"/></target></target_list></frame>')
    path.write_text(f'<?xml version="1.0"?>\n<sequence name="MVI_1">\n{"".join(frames)}\n</sequence>\n')
    return path


def write(fmt: str, tmp_path: Path) -> Path:
    if fmt == "mot":
        write_mot(tmp_path / "seq", INFO, GT)
        return tmp_path / "seq" / "gt" / "gt.txt"
    if fmt == "coco":
        return write_coco(tmp_path / "gt.json", INFO, GT, image_files=[p.name for p in images(tmp_path)])
    if fmt == "cvat":
        return write_cvat(tmp_path / "gt.xml", INFO, GT)
    if fmt == "native":
        return write_native(tmp_path / "clip.omnibench.json", INFO, GT, frames=tmp_path / "frames.mp4")
    if fmt == "yolo":
        write_yolo(tmp_path / "yolo", INFO, ANONYMOUS, image_files=images(tmp_path))
        return tmp_path / "yolo"
    if fmt == "voc":
        write_voc(tmp_path / "voc", INFO, ANONYMOUS, image_files=images(tmp_path))
        return tmp_path / "voc"
    assert fmt == "detrac"
    return detrac_xml(tmp_path / "MVI_1.xml")


def result_file(path: Path, ids: bool = True) -> Path:
    rows = [f"{f + 1},{k + 1 if ids else -1},{b.x:g},{b.y:g},{b.w:g},{b.h:g},1,-1,-1,-1"
            for f in range(N) for k, b in enumerate(boxes(f))]
    path.write_text("\n".join(rows) + "\n")
    return path


FORMATS = ["mot", "coco", "cvat", "native", "yolo", "voc", "detrac"]


@pytest.mark.parametrize("fmt", FORMATS)
def test_evaluate_reads_each_format_without_frames(fmt, tmp_path, capsys):
    gt = write(fmt, tmp_path)
    ids = fmt not in ("yolo", "voc")
    out = tmp_path / "m.json"
    main(["evaluate", "--gt", str(gt), "--pred", str(result_file(tmp_path / "p.txt", ids=ids)), "--size",
          f"{W}x{H}", "--fps", "10", "-o", str(out)])
    assert f"recall 100.0% ({2 * N}/{2 * N} instances)" in capsys.readouterr().out
    m = next(iter(RunEvaluation.load(out).methods.values()))
    assert m.localisation.matches == 2 * N and m.false_positives.fp == 0
    if ids:
        assert m.tracking.clear["mota"] == pytest.approx(1.0) and m.tracking.clear["idsw"] == 0


def test_evaluate_reads_its_own_wheelchair_code(tmp_path, capsys):
    """omnibench writes wheelchairs as MOT class 14; ``--size`` reads the sequence's seqinfo.ini class list."""
    gt = write("mot", tmp_path)
    assert any(line.split(",")[7] == "14" for line in gt.read_text().splitlines())
    main(["evaluate", "--gt", str(gt), "--pred", str(result_file(tmp_path / "p.txt")), "--size", f"{W}x{H}"])
    text = capsys.readouterr().out
    assert "detection rate wheelchair: 100.0 %" in text


@pytest.mark.parametrize("fmt", ["coco", "cvat", "native"])
def test_a_size_the_annotation_contradicts_is_refused(fmt, tmp_path, capsys):
    gt = write(fmt, tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["evaluate", "--gt", str(gt), "--pred", str(result_file(tmp_path / "p.txt")), "--size", "300x100"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and f"images are {W}x{H}, --size says 300x100" in err[0]


def test_detrac_without_frames_counts_frames_to_the_last_annotated_one(tmp_path, capsys):
    gt = write("detrac", tmp_path)
    out = tmp_path / "m.json"
    main(["evaluate", "--gt", str(gt), "--pred", str(result_file(tmp_path / "p.txt")), "--size", f"{W}x{H}",
          "-o", str(out)])
    m = next(iter(RunEvaluation.load(out).methods.values()))
    assert m.localisation.instances == 2 * N
    late = tmp_path / "q.txt"
    late.write_text(f"{N + 1},1,10,20,30,20,1,-1,-1,-1\n")
    with pytest.raises(SystemExit):  # a row past the last annotated frame cannot be scored
        main(["evaluate", "--gt", str(gt), "--pred", str(late), "--size", f"{W}x{H}"])
    assert f"past the clip's last frame {N}" in capsys.readouterr().err
