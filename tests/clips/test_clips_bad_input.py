"""Bad input gives one-line errors naming the file and the line, row or frame (``docs/formats.md``)."""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np
import pytest

from omnibench.clips.classes import ClassMap
from omnibench.clips.formats.cdnet import read_cdnet
from omnibench.clips.formats.coco import read_coco, write_coco
from omnibench.clips.formats.cvat import read_cvat
from omnibench.clips.formats.mot import read_mot, read_mot_results
from omnibench.clips.formats.native import read_native, write_native
from omnibench.clips.formats.options import ReadOptions
from omnibench.clips.loader import open_manifest
from omnibench.clips.model import ClipInfo
from omnibench.clips.sources import ImageFolderSource, VideoSource
from omnibench.errors import OmnibenchError
from tests.clips.clips_factory import native_clip, write_images, write_video


def _native(tmp: Path, edit: Callable[[dict], None]) -> Callable[[], object]:
    path = native_clip(tmp, num_frames=6)
    doc = json.loads(path.read_text())
    edit(doc)
    path.write_text(json.dumps(doc, indent=1))
    return lambda: read_native(path)


def _row(doc: dict, k: int, column: str, value) -> None:
    doc["objects"]["rows"][k][doc["objects"]["columns"].index(column)] = value


def _mot(tmp: Path, lines: list[str], class_map=None) -> Callable[[], object]:
    (tmp / "seq" / "gt").mkdir(parents=True)
    write_video(tmp / "seq" / "video.avi", 5, (64, 32))
    (tmp / "seq" / "gt" / "gt.txt").write_text("\n".join(lines) + "\n")
    (tmp / "seq" / "seqinfo.ini").write_text("[Sequence]\nname=s\nframeRate=10\nseqLength=5\nimWidth=64\nimHeight=32\n")
    return lambda: read_mot(tmp / "seq", ReadOptions(class_map=class_map))


_OK = "1,1,1,2,3,4,1,1,1"


def _cvat(tmp: Path, body: str) -> Callable[[], object]:
    write_video(tmp / "v.avi", 5, (64, 32))
    (tmp / "a.xml").write_text('<?xml version="1.0"?>\n<annotations>\n<version>1.1</version>\n'
                               "<meta><task><size>5</size></task></meta>\n" + body + "\n</annotations>\n")
    return lambda: read_cvat(tmp / "a.xml")


_LAUGHS = ('<?xml version="1.0"?>\n<!DOCTYPE lolz [\n <!ENTITY lol "lol">\n'
           + "".join(f' <!ENTITY lol{k} "{("&lol" + (str(k - 1) if k > 1 else "") + ";") * 10}">\n'
                     for k in range(1, 10))
           + ']>\n<annotations><version>&lol9;</version></annotations>\n')


def _cvat_raw(tmp: Path, text: str) -> Callable[[], object]:
    write_video(tmp / "v.avi", 5, (64, 32))
    (tmp / "a.xml").write_text(text)
    return lambda: read_cvat(tmp / "a.xml")


def _cvat_oversized(tmp: Path, monkeypatch) -> Callable[[], object]:
    from omnibench.clips.formats import xmltree

    thunk = _cvat(tmp, "")
    monkeypatch.setattr(xmltree, "MAX_XML_BYTES", 64)
    monkeypatch.setattr(xmltree.parse_xml, "__defaults__", (64,))
    return thunk


def _coco(tmp: Path, edit: Callable[[dict], None]) -> Callable[[], object]:
    write_images(tmp / "img", 3, (32, 16))
    from omnibench.camera.seam import Box
    from omnibench.clips.model import GroundTruthObject

    info = ClipInfo("c", 10.0, (32, 16), 3, "perspective")
    gt = {0: (GroundTruthObject(1, "vehicle", Box(1, 1, 4, 4)),), 2: (GroundTruthObject(1, "vehicle", Box(2, 2, 4, 4)),)}
    path = write_coco(tmp / "c.json", info, gt, image_files=[f"img/{i:06d}.png" for i in range(3)])
    doc = json.loads(path.read_text())
    edit(doc)
    path.write_text(json.dumps(doc))
    return lambda: read_coco(path)


def _cdnet(tmp: Path, label_size=(32, 16), temporal="2 4", label_value=255) -> Callable[[], object]:
    folder = tmp / "cd"
    write_images(folder / "input", 4, (32, 16), pattern="in%06d.jpg", first=1)
    (folder / "groundtruth").mkdir()
    for i in range(1, 5):
        mask = np.zeros((label_size[1], label_size[0]), np.uint8)
        mask[2:6, 2:9] = label_value
        cv2.imwrite(str(folder / "groundtruth" / f"gt{i:06d}.png"), mask)
    (folder / "temporalROI.txt").write_text(temporal)
    return lambda: read_cdnet(folder, ReadOptions(class_map=ClassMap({"255": "vehicle"})))


def _truncated_video(tmp: Path) -> Callable[[], object]:
    path = tmp / "t.mkv"
    rng = np.random.default_rng(1)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"FFV1"), 15, (64, 48))
    for _ in range(30):
        writer.write(rng.integers(0, 255, (48, 64, 3), dtype=np.uint8))
    writer.release()
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * 0.6)])
    return lambda: list(VideoSource(path))


def _empty_video(tmp: Path) -> Callable[[], object]:
    path = tmp / "empty.avi"
    cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 15, (64, 48)).release()
    return lambda: VideoSource(path)


def _missing_image(tmp: Path) -> Callable[[], object]:
    write_images(tmp / "f", 5, (16, 8))
    (tmp / "f" / "000002.png").unlink()
    return lambda: ImageFolderSource(tmp / "f")


def _corrupt_image(tmp: Path) -> Callable[[], object]:
    write_images(tmp / "f", 3, (16, 8))
    (tmp / "f" / "000001.png").write_bytes(b"not a png")
    return lambda: list(ImageFolderSource(tmp / "f"))


def _manifest(tmp: Path, text: str, monkeypatch) -> Callable[[], object]:
    monkeypatch.delenv("OMNIBENCH_DATA", raising=False)
    (tmp / "m.yaml").write_text(text)
    return lambda: open_manifest(tmp / "m.yaml")


_MANIFEST = ("id: x\ndata_source: the X dataset (example.org)\nformat: mot\npath: ${OMNIBENCH_DATA}/x\n"
             "projection: equirect\nexhaustive: false\n")

# (case id, builder(tmp, monkeypatch) -> thunk, expected location regex, expected message fragment)
CASES = [
    ("missing frames", lambda t, m: _native(t, lambda d: d.update(frames="nope.mkv")),
     r"nope\.mkv", "frames not found"),
    ("frame count mismatch", lambda t, m: _native(t, lambda d: d["info"].update(num_frames=8)),
     r"frames\.mkv", "frame count mismatch: the frames hold 6 frames"),
    ("negative box", lambda t, m: _native(t, lambda d: _row(d, 4, "w", -3.0)),
     r"clip\.omnibench\.json: objects\.rows\[4\] \(frame 2\)", "negative width"),
    ("NaN box", lambda t, m: _native(t, lambda d: _row(d, 2, "y", float("nan"))),
     r"clip\.omnibench\.json: objects\.rows\[2\] \(frame 1\)", "NaN"),
    ("negative box in the Parquet sidecar", lambda t, m: _parquet_negative(t),
     r"p\.objects\.parquet: row\[5\] \(frame 2\)", "negative width or height"),
    ("duplicate id in a frame", lambda t, m: _native(t, lambda d: _row(d, 1, "track_id", 1)),
     r"objects\.rows\[1\] \(frame 1\)", "duplicate track id 1 in frame 1 "),
    ("non-canonical class (native)", lambda t, m: _native(t, lambda d: _row(d, 0, "cls", "car")),
     r"objects\.rows\[0\]", "not canonical"),
    ("malformed JSON line", lambda t, m: _bad_json(t),
     r"clip\.omnibench\.json:4\b", "malformed JSON: Expecting ',' delimiter"),
    ("MOT malformed CSV line", lambda t, m: _mot(t, [_OK, "2,1,5,5"]), r"gt\.txt:2\b", "malformed line"),
    ("MOT non-numeric field", lambda t, m: _mot(t, [_OK, "3,1,5,x,3,4,1,1,1"]), r"gt\.txt:2\b", "'x' is not a number"),
    ("MOT unknown class", lambda t, m: _mot(t, [_OK, "2,1,1,2,3,4,1,42,1"]), r"gt\.txt:2\b",
     "unknown class label '42'"),
    ("MOT class not in the manifest map", lambda t, m: _mot(t, [_OK, "2,2,1,2,3,4,1,3,1"], ClassMap({"1": "pedestrian"})),
     r"gt\.txt:2\b", "unknown class label '3'"),
    ("MOT negative box", lambda t, m: _mot(t, [_OK, "2,1,1,2,-3,4,1,1,1"]), r"gt\.txt:2\b", "negative"),
    ("MOT duplicate id in a frame", lambda t, m: _mot(t, [_OK, "1,1,9,9,3,4,1,1,1"]), r"gt\.txt:2 \(frame 1\)",
     "duplicate track id 1"),
    ("MOT frame beyond the sequence", lambda t, m: _mot(t, [_OK, "9,1,1,2,3,4,1,1,1"]), r"gt\.txt:2\b",
     "outside the clip"),
    ("tracker result malformed line", lambda t, m: _results(t), r"res\.txt:2\b", "malformed line"),
    ("CVAT malformed XML", lambda t, m: _cvat(t, '<track id="1" label="car">\n<box frame="0"</track>'),
     r"a\.xml:6\b", "malformed XML"),
    ("CVAT with a DOCTYPE", lambda t, m: _cvat_raw(t, '<?xml version="1.0"?>\n<!DOCTYPE annotations>\n'
                                                  '<annotations></annotations>\n'), r"a\.xml:2\b",
     "DOCTYPE or entity declaration is refused"),
    ("CVAT billion laughs", lambda t, m: _cvat_raw(t, _LAUGHS), r"a\.xml:\d+", "DOCTYPE or entity declaration"),
    ("CVAT larger than the limit", lambda t, m: _cvat_oversized(t, m), r"a\.xml$", "MiB an annotation file may have"),
    ("CVAT empty file", lambda t, m: _cvat_raw(t, ""), r"a\.xml:1\b", "malformed XML: no element found"),
    ("CVAT unknown label", lambda t, m: _cvat(t, '<track id="1" label="zeppelin">\n</track>'), r"a\.xml:5\b",
     "unknown class label 'zeppelin'"),
    ("CVAT negative box", lambda t, m: _cvat(
        t, '<track id="1" label="car">\n<box frame="1" outside="0" xtl="9" ytl="1" xbr="2" ybr="5"/>\n</track>'),
     r"a\.xml:6 \(track 1, frame 2\)", "negative width"),
    ("CVAT frame outside the task", lambda t, m: _cvat(
        t, '<track id="1" label="car">\n<box frame="7" outside="0" xtl="1" ytl="1" xbr="2" ybr="5"/>\n</track>'),
     r"a\.xml:6\b", "outside the task"),
    ("COCO bad bbox", lambda t, m: _coco(t, lambda d: d["annotations"][1].update(bbox=[1, 2, "w", 4])),
     r"c\.json: annotations\[1\] \(frame 3\)", "bbox must be"),
    ("COCO unknown category", lambda t, m: _coco(t, lambda d: d["categories"].__setitem__(0, {"id": 1, "name": "ufo"})),
     r"c\.json: annotations\[0\] \(frame 1\)", "unknown class label 'ufo'"),
    ("COCO missing frame", lambda t, m: _coco(t, lambda d: d["images"].pop(1)),
     r"c\.json: image img/000002\.png", "missing frames"),
    ("label mask of the wrong size", lambda t, m: _cdnet(t, label_size=(30, 16)),
     r"gt000002\.png frame 2", "label mask is 30x16, expected 32x16"),
    ("label mask with a non-CDnet value", lambda t, m: _cdnet(t, label_value=200),
     r"gt000002\.png frame 2", "not CDnet codes"),
    ("malformed temporal ROI", lambda t, m: _cdnet(t, temporal="2 x"), r"temporalROI\.txt:1\b", "two frame numbers"),
    ("empty video", lambda t, m: _empty_video(t), r"empty\.avi", "empty video"),
    ("truncated video", lambda t, m: _truncated_video(t), r"t\.mkv frame \d+", "truncated or corrupt video"),
    ("missing image in a folder", lambda t, m: _missing_image(t), r"000002\.png", "missing image after frame 2 (1-based)"),
    ("corrupt image", lambda t, m: _corrupt_image(t), r"000001\.png frame 2", "cannot read frame image"),
    ("data root unset", lambda t, m: _manifest(t, _MANIFEST, m), r"m\.yaml: path",
     "OMNIBENCH_DATA is not set; this clip is the X dataset (example.org)"),
    ("manifest unknown key", lambda t, m: _manifest(t, _MANIFEST + "exhaustiv: true\n", m), r"m\.yaml: exhaustiv",
     "unknown key"),
]


def _bad_json(tmp: Path) -> Callable[[], object]:
    path = native_clip(tmp, num_frames=3)
    lines = path.read_text().splitlines()
    lines[2] = lines[2].replace(",", "")  # "schema_version": 1 without its comma: noticed on line 4
    path.write_text("\n".join(lines))
    return lambda: read_native(path)


def _parquet_negative(tmp: Path) -> Callable[[], object]:
    import pandas as pd

    clip = read_native(native_clip(tmp, num_frames=4))
    path = write_native(tmp / "p.omnibench.json", clip.info, clip.ground_truth, frames="frames.mkv", parquet=True)
    table = tmp / "p.objects.parquet"
    df = pd.read_parquet(table)
    df.loc[5, "h"] = -1.0
    df.to_parquet(table)
    return lambda: read_native(path)


def _results(tmp: Path) -> Callable[[], object]:
    (tmp / "res.txt").write_text("1,1,2,3,4,5,1,-1,-1,-1\n1,2,3\n")
    return lambda: read_mot_results(tmp / "res.txt")


@pytest.mark.parametrize(("builder", "where", "what"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_gives_one_line_naming_file_and_place(tmp_path, monkeypatch, builder, where, what):
    thunk = builder(tmp_path, monkeypatch)
    with pytest.raises(OmnibenchError) as info:
        thunk()
    line = info.value.one_line()
    assert "\n" not in line
    assert re.search(where, info.value.where), (info.value.where, where)
    assert what in info.value.what, line


def test_there_are_at_least_fifteen_cases():
    assert len(CASES) >= 15


def _non_utf8(tmp: Path) -> Path:
    folder = write_images(tmp / "frames", 3, (32, 16))
    return folder.rename(tmp / os.fsdecode(b"frames-\xff"))


def test_image_folder_with_a_non_utf8_name_is_read_not_crashed(tmp_path):
    """OpenCV segfaults on such names; images are decoded from their bytes instead."""
    source = ImageFolderSource(_non_utf8(tmp_path), fps=10)
    frames = list(source)
    assert len(frames) == 3 and frames[0].shape == (16, 32, 3)


def test_video_with_a_non_utf8_name_is_refused_in_one_line(tmp_path):
    path = tmp_path / os.fsdecode(b"video-\xfe.avi")
    write_video(tmp_path / "v.avi", 3, (32, 16))
    (tmp_path / "v.avi").rename(path)
    with pytest.raises(OmnibenchError) as info:
        VideoSource(path)
    assert "path is not valid UTF-8" in info.value.what
    assert "\\xfe" in info.value.where
    info.value.one_line().encode("utf-8")  # printable
