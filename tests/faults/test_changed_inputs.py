"""Changed inputs of a real clip are part of its jobs' identity (docs/guarantees.md, "A changed input is noticed").

For each kind of input (frame images, a video, a native Parquet ground truth, a COCO image folder, a MOT
``gt.txt`` inside and outside the manifest's data folder, a 3 MB ``gt.txt`` edited in the middle, the manifest,
a camera block and a camera file, CDnet label images): a cached run, an unchanged rerun that reuses every job,
then the edit; the rerun recomputes, says in one line which input changed, and has the metrics of a ``--force``
run (and not those of the cached run).
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pytest

from omnibench.camera.seam import Box
from omnibench.clips.formats.coco import write_coco
from omnibench.clips.formats.mot import write_mot
from omnibench.clips.formats.native import write_native
from omnibench.clips.model import ClipInfo, ClipInput, GroundTruthObject
from omnibench.runner import inputs
from tests.clips.test_clips_cdnet import _folder as cdnet_folder
from tests.faults.harness import run_cli
from tests.runner.conftest import metrics_of

SIZE = (160, 80)
FRAMES = 16
#: The dark background of every frame, and a bright square moving right (the vehicle of :func:`objects`).
BACKGROUND, SQUARE = 40, 230


def square_box(i: int) -> Box:
    return Box(10.0 + 6.0 * i, 30.0, 24.0, 16.0)


def objects() -> dict[int, tuple[GroundTruthObject, ...]]:
    """The moving square (a vehicle, track 1) and a standing pedestrian (track 2) in every frame."""
    return {i: (GroundTruthObject(1, "vehicle", square_box(i)),
                GroundTruthObject(2, "pedestrian", Box(130.0, 10.0, 8.0, 20.0))) for i in range(FRAMES)}


def frame(i: int, square: bool = True) -> np.ndarray:
    rng = np.random.default_rng(i)
    img = np.full((SIZE[1], SIZE[0], 3), BACKGROUND, np.uint8) + rng.integers(0, 6, (SIZE[1], SIZE[0], 3), np.uint8)
    if square:
        b = square_box(i)
        img[int(b.y):int(b.y + b.h), int(b.x):int(b.x + b.w)] = SQUARE
    return img


def write_frames(folder: Path, square: bool = True, pattern: str = "%06d.png", first: int = 0) -> list[str]:
    folder.mkdir(parents=True, exist_ok=True)
    names = [pattern % (i + first) for i in range(FRAMES)]
    for i, name in enumerate(names):
        assert cv2.imwrite(str(folder / name), frame(i, square))
    return names


def write_video(path: Path, square: bool = True) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"FFV1"), 15.0, SIZE)
    assert writer.isOpened()
    for i in range(FRAMES):
        writer.write(frame(i, square))
    writer.release()
    return path


def info(clip_id: str = "highway", camera: dict | None = None) -> ClipInfo:
    return ClipInfo(clip_id, 15.0, SIZE, FRAMES, "perspective", camera=camera or {}, exhaustive=True)


MANIFEST = """\
manifest_version: 1
id: highway
data_source: a test clip
format: {format}
path: ${{OMNIBENCH_DATA}}/{path}
{extra}projection: perspective
fps: 15
camera: {{}}
exhaustive: true
"""


def manifest(tmp: Path, path: str, format: str = "mot", extra: str = "") -> Path:
    """A manifest in ``tmp/annotations`` naming data under the data root ``tmp/data``."""
    out = tmp / "annotations" / "highway.yaml"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(MANIFEST.format(format=format, path=path, extra=extra))
    return out


def mot_sequence(folder: Path, camera: dict | None = None) -> Path:
    write_frames(folder / "img1", pattern="%06d.png", first=1)
    write_mot(folder, info(camera=camera), objects(), frames=folder / "img1")
    return folder


def edit_text(path: Path, old: str, new: str, count: int = -1) -> None:
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new, count))


def blank_frames(folder: Path) -> None:
    for k, name in enumerate(sorted(p.name for p in folder.iterdir())):
        assert cv2.imwrite(str(folder / name), frame(k, square=False))


def mot_classes_to_pedestrian(gt: Path) -> None:
    """Every row's class code (column 8) becomes the pedestrian's."""
    rows = [line.split(",") for line in gt.read_text().splitlines()]
    pedestrian = next(r[7] for r in rows if r[1] == "2")
    gt.write_text("".join(",".join([*r[:7], pedestrian, *r[8:]]) + "\n" for r in rows))


@dataclass(frozen=True)
class Kind:
    """One kind of input: ``build(tmp)`` writes the clip and returns its config line, ``edit(tmp)`` changes the
    input, ``says`` is what the change line names."""

    id: str
    build: Callable[[Path], str]
    edit: Callable[[Path], None]
    says: str


def _image_folder(tmp: Path) -> str:
    write_frames(tmp / "clip" / "img")
    return f"path: {write_native(tmp / 'clip' / 'clip.omnibench.json', info(), objects(), frames='img')}"


def _video(tmp: Path) -> str:
    write_video(tmp / "clip" / "frames.mkv")
    return f"path: {write_native(tmp / 'clip' / 'clip.omnibench.json', info(), objects(), frames='frames.mkv')}"


def _native_parquet(tmp: Path) -> str:
    write_frames(tmp / "clip" / "img")
    path = write_native(tmp / "clip" / "clip.omnibench.json", info(), objects(), frames="img", parquet=True)
    assert (tmp / "clip" / "clip.objects.parquet").is_file()
    return f"path: {path}"


def _move_boxes(tmp: Path) -> None:
    table = tmp / "clip" / "clip.objects.parquet"
    df = pd.read_parquet(table)
    df["y"] = df["y"] - 25.0
    df.to_parquet(table, index=False)


def _coco(tmp: Path) -> str:
    names = write_frames(tmp / "coco" / "images", pattern="frame_%04d.png", first=1)
    path = write_coco(tmp / "coco" / "instances.json", info(), objects(), image_files=[f"images/{n}" for n in names])
    return f"path: {path}"


def _mot_manifest(tmp: Path) -> str:
    mot_sequence(tmp / "data" / "seq")
    return f"manifest: {manifest(tmp, 'seq')}"


def _mot_outside(tmp: Path) -> str:
    """The annotation outside the data folder the manifest names (``path``), beside it under the data root."""
    mot_sequence(tmp / "data" / "seq")
    (tmp / "data" / "labels").mkdir(parents=True)
    (tmp / "data" / "seq" / "gt" / "gt.txt").rename(tmp / "data" / "labels" / "seq-gt.txt")
    (tmp / "data" / "seq" / "seqinfo.ini").unlink()
    return f"manifest: {manifest(tmp, 'seq', extra=OUTSIDE)}"


OUTSIDE = "annotation: ../labels/seq-gt.txt\nframes: img1\n"

#: Rows of the 3 MB ``gt.txt``: a class the manifest maps to no object, before and after the scored rows, with
#: long numbers (few rows to parse).
PADDING_ROWS = 4_000
LONG_ONE = "1." + "0" * 190


def _big_gt(tmp: Path) -> str:
    seq = mot_sequence(tmp / "data" / "seq")
    gt = seq / "gt" / "gt.txt"
    pad = [f"{1 + k % FRAMES},{1000 + k},{LONG_ONE},{LONG_ONE},{LONG_ONE},{LONG_ONE},1,99,1" for k in range(PADDING_ROWS)]
    half = PADDING_ROWS // 2
    gt.write_text("\n".join(pad[:half]) + "\n" + gt.read_text() + "\n".join(pad[half:]) + "\n")
    assert gt.stat().st_size > 3_000_000
    codes = dict(line.split("=", 1) for line in (seq / "seqinfo.ini").read_text().splitlines() if "=" in line)
    classes = {code.split(":")[0]: code.split(":")[1] for code in codes["classes"].split(",")}
    class_map = "".join(f'  "{k}": {v}\n' for k, v in classes.items()) + '  "99": null\n'
    edit_text(seq / "seqinfo.ini", f"classes={codes['classes']}\n", "")
    return f"manifest: {manifest(tmp, 'seq', extra='class_map:' + chr(10) + class_map)}"


def _edit_big_gt_keep_size_and_mtime(tmp: Path) -> None:
    """Move the square's boxes 6 px down (rows more than 1 MiB from either end of the file), keeping the size,
    then set the modification time back."""
    gt = tmp / "data" / "seq" / "gt" / "gt.txt"
    st = gt.stat()
    rows = gt.read_bytes().split(b"\n")
    offset, edited = 0, []
    for k, row in enumerate(rows):
        fields = row.split(b",")
        if len(fields) > 3 and fields[1] == b"1" and fields[3] == b"30":
            rows[k] = b",".join([*fields[:3], b"36", *fields[4:]])
            edited.append(offset)
        offset += len(row) + 1
    assert len(edited) == FRAMES and min(edited) > 1 << 20 and max(edited) < st.st_size - (1 << 20)
    gt.write_bytes(b"\n".join(rows))
    os.utime(gt, ns=(st.st_atime_ns, st.st_mtime_ns))
    after = gt.stat()
    assert (after.st_size, after.st_mtime_ns) == (st.st_size, st.st_mtime_ns)


def _camera_file(tmp: Path) -> str:
    mot_sequence(tmp / "data" / "seq")
    return f"path: {tmp / 'data' / 'seq'}"


CDNET_CLASSES = 'class_map:\n  "255": vehicle\n'


def _cdnet(tmp: Path) -> str:
    folder = cdnet_folder(tmp / "data")
    return f"manifest: {manifest(tmp, folder.name, format='cdnet', extra=CDNET_CLASSES)}"


def _move_label(tmp: Path) -> None:
    path = tmp / "data" / "highway" / "groundtruth" / "gt000004.png"
    mask = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    mask[mask == 255] = 0
    mask[20:28, 4:20] = 255
    assert cv2.imwrite(str(path), mask)


CAMERA = '{"height_m": 3.0, "perspective": {"focal_px": 150.0, "tilt_deg": 20.0}}'

KINDS = [
    Kind("image folder frames", _image_folder, lambda t: blank_frames(t / "clip" / "img"),
         "16 frame images changed (first img/000000.png)"),
    Kind("video", _video, lambda t: write_video(t / "clip" / "frames.mkv", square=False), "video frames.mkv changed"),
    Kind("native parquet ground truth", _native_parquet, _move_boxes, "annotation clip.objects.parquet changed"),
    Kind("coco image folder", _coco, lambda t: blank_frames(t / "coco" / "images"),
         "16 frame images changed (first images/frame_0001.png)"),
    Kind("mot gt.txt", _mot_manifest, lambda t: mot_classes_to_pedestrian(t / "data" / "seq" / "gt" / "gt.txt"),
         "annotation gt/gt.txt changed"),
    Kind("mot gt.txt outside the data folder", _mot_outside,
         lambda t: mot_classes_to_pedestrian(t / "data" / "labels" / "seq-gt.txt"), "annotation labels/seq-gt.txt changed"),
    Kind("3 MB gt.txt edited in the middle, same size and mtime", _big_gt, _edit_big_gt_keep_size_and_mtime,
         "annotation gt/gt.txt changed"),
    Kind("manifest", _mot_manifest, lambda t: edit_text(t / "annotations" / "highway.yaml", "exhaustive: true",
                                                         "exhaustive: false"), "manifest highway.yaml changed"),
    Kind("camera block of the manifest", _mot_manifest,
         lambda t: edit_text(t / "annotations" / "highway.yaml", "camera: {}", f"camera: {CAMERA}"),
         "manifest highway.yaml changed"),
    Kind("camera in seqinfo.ini", _camera_file,
         lambda t: edit_text(t / "data" / "seq" / "seqinfo.ini", "camera={}", f"camera={CAMERA}"),
         "annotation seqinfo.ini changed"),
    Kind("cdnet label image", _cdnet, _move_label, "label image groundtruth/gt000004.png changed"),
]

CONFIG = """\
name: changed
clips:
  - {clip}
    id: highway
detectors:
  - name: mog2
evaluation:
  bootstrap: 10
  warmup_frames: 0
report:
  formats: []
robustness:
  rescore: false
"""


@pytest.fixture
def settled(monkeypatch):
    """Kept hashes are trusted at once (a file hashed within the settle time would be hashed again anyway, which
    would hide a fault of the size and time checks)."""
    monkeypatch.setattr(inputs, "SETTLE_NS", -1)


def _run(config: Path, run_dir: Path, capsys, *extra: str) -> tuple[str, str]:
    code, out, err = run_cli(["run", str(config), "--run-dir", str(run_dir), "--workers", "1", *extra], capsys)
    assert code == 0, err
    assert "Traceback" not in err
    return out, err


def _jobs(out: str) -> tuple[int, int]:
    found = re.search(r"jobs: (\d+) computed, (\d+) reused", out)
    assert found, out
    return int(found.group(1)), int(found.group(2))


def _changes(err: str) -> list[str]:
    return [line for line in err.splitlines() if "since the cached run" in line]


@pytest.mark.parametrize("kind", KINDS, ids=[k.id for k in KINDS])
def test_an_edited_input_is_noticed_and_its_jobs_recomputed(kind, tmp_path, monkeypatch, capsys, settled):
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("OMNIBENCH_DATA", str(tmp_path / "data"))
    config = tmp_path / "c.yaml"
    config.write_text(CONFIG.format(clip=kind.build(tmp_path)))
    out, _ = _run(config, tmp_path / "cached", capsys)
    computed, reused = _jobs(out)
    assert computed == 2 and reused == 0
    out, err = _run(config, tmp_path / "unchanged", capsys)
    assert _jobs(out) == (0, 2) and not _changes(err), err
    kind.edit(tmp_path)
    out, err = _run(config, tmp_path / "edited", capsys)
    assert _jobs(out) == (2, 0), out
    assert _changes(err) == [f"clip highway: {kind.says} since the cached run; recomputing"], err
    _run(config, tmp_path / "forced", capsys, "--force")
    assert metrics_of(tmp_path / "edited") == metrics_of(tmp_path / "forced")
    assert metrics_of(tmp_path / "edited") != metrics_of(tmp_path / "cached")
    out, err = _run(config, tmp_path / "again", capsys)
    assert _jobs(out) == (0, 2) and not _changes(err), err


def test_an_input_edited_back_reuses_the_jobs_of_its_first_content(tmp_path, monkeypatch, capsys, settled):
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    config = tmp_path / "c.yaml"
    config.write_text(CONFIG.format(clip=_video(tmp_path)))
    video = tmp_path / "clip" / "frames.mkv"
    original = video.read_bytes()
    _run(config, tmp_path / "first", capsys)
    write_video(video, square=False)
    assert _jobs(_run(config, tmp_path / "blank", capsys)[0]) == (2, 0)
    video.write_bytes(original)
    out, err = _run(config, tmp_path / "back", capsys)
    assert _jobs(out) == (0, 2) and not _changes(err), err
    assert metrics_of(tmp_path / "back") == metrics_of(tmp_path / "first")


# -- the fingerprint store ------------------------------------------------------------------------------------


def _files(tmp: Path, n: int = 3, size: int = 50_000) -> list[ClipInput]:
    rng = np.random.default_rng(0)
    out = []
    for k in range(n):
        path = tmp / "data" / f"{k:03d}.bin"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(rng.integers(0, 256, size, dtype=np.uint8).tobytes())
        out.append(ClipInput("frame image", path))
    return out


def test_kept_hashes_are_reused_and_a_file_hashed_while_fresh_is_hashed_again(tmp_path, monkeypatch):
    files = _files(tmp_path)
    record = tmp_path / "cache" / "inputs" / "clip.json"
    first = inputs.check_inputs(files, record)
    assert first.hashed_bytes == 150_000 and first.change is None
    again = inputs.check_inputs(files, record)  # written just now: not settled, hashed again
    assert again.hashed_bytes == 150_000 and again.identity == first.identity
    monkeypatch.setattr(inputs, "SETTLE_NS", -1)
    inputs.check_inputs(files, record)
    settled = inputs.check_inputs(files, record)
    assert settled.hashed_bytes == 0 and settled.identity == first.identity and settled.change is None


def test_the_sampled_blocks_catch_an_edit_where_the_file_times_say_nothing(tmp_path, monkeypatch):
    """A file system that keeps no status-change time, and an edit that sets the modification time back: only the
    sampled blocks (here the middle one) differ, and the file is hashed again."""
    monkeypatch.setattr(inputs, "SETTLE_NS", -1)
    files = _files(tmp_path)
    record = tmp_path / "inputs.json"
    before = inputs.check_inputs(files, record)
    path = files[1].path
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    st = path.stat()
    doc = json.loads(record.read_text())
    for entry in doc["files"]:
        if entry["path"] == str(path):
            entry["mtime_ns"], entry["ctime_ns"] = st.st_mtime_ns, st.st_ctime_ns
    record.write_text(json.dumps(doc))
    after = inputs.check_inputs(files, record)
    assert after.identity != before.identity and after.hashed_bytes == 50_000
    assert after.change == "frame image 001.bin changed"


def test_the_change_line_names_added_removed_and_changed_inputs(tmp_path, monkeypatch):
    monkeypatch.setattr(inputs, "SETTLE_NS", -1)
    files = _files(tmp_path, n=4)
    record = tmp_path / "inputs.json"
    inputs.check_inputs(files[:3], record)
    files[0].path.write_bytes(b"changed")
    files[2].path.unlink()
    check = inputs.check_inputs([files[0], files[1], files[2], files[3]], record)
    assert check.change == "frame image 000.bin changed, frame image 002.bin removed, frame image 003.bin added"
    assert inputs.check_inputs(files[:2], record).change == "2 frame images removed (first 002.bin)"


def test_a_damaged_record_is_ignored_and_written_again(tmp_path):
    files = _files(tmp_path, n=1)
    record = tmp_path / "inputs.json"
    record.write_text("{not json")
    check = inputs.check_inputs(files, record)
    assert check.change is None and check.hashed_bytes == 50_000
    assert json.loads(record.read_text())["identity"] == check.identity


def test_an_input_that_cannot_be_read_is_one_error_naming_it(tmp_path):
    from omnibench.errors import OmnibenchError

    files = _files(tmp_path, n=1)
    files[0].path.unlink()
    files[0].path.mkdir()  # a folder where the file was: opening it fails, for root too
    with pytest.raises(OmnibenchError, match="cannot read this frame image") as exc:
        inputs.check_inputs(files, tmp_path / "inputs.json")
    assert exc.value.where == str(files[0].path)


def test_every_reader_lists_the_files_it_reads(tmp_path, monkeypatch):
    """The inputs of each kind above, by role and name relative to the clip's folder."""
    from omnibench.clips.loader import open_clip, open_manifest

    monkeypatch.setenv("OMNIBENCH_DATA", str(tmp_path / "data"))
    line = _cdnet(tmp_path)
    clip = open_manifest(line.split(": ", 1)[1])
    roles = [i.role for i in clip.inputs]
    assert roles[:3] == ["manifest", "annotation", "ROI image"]
    assert roles.count("frame image") == 6 and roles.count("label image") == 6
    native = Path(_native_parquet(tmp_path / "n").split(": ", 1)[1])
    assert [(i.role, i.path.name) for i in open_clip(native).inputs][:3] == \
        [("annotation", "clip.omnibench.json"), ("annotation", "clip.objects.parquet"), ("frame image", "000000.png")]
    seq = _camera_file(tmp_path / "m")
    assert [(i.role, i.path.name) for i in open_clip(seq.split(": ", 1)[1]).inputs][:3] == \
        [("annotation", "gt.txt"), ("annotation", "seqinfo.ini"), ("frame image", "000001.png")]


@pytest.mark.parametrize(("fmt", "dst", "annotations"), [
    ("cvat", "a.xml", ["a.xml"]), ("coco", "c.json", ["c.json"]), ("mot", "seq", ["gt.txt", "seqinfo.ini"]),
    ("yolo", "yolo", ["data.yaml", "000000.txt", "000001.txt", "000002.txt", "000003.txt"]),
    ("voc", "voc", ["000000.xml", "000001.xml", "000002.xml", "000003.xml"])])
def test_the_converted_formats_list_their_annotation_files_and_frames(tmp_path, fmt, dst, annotations):
    from omnibench.clips.convert import convert_clip
    from omnibench.clips.formats.native import read_native
    from omnibench.clips.loader import open_clip
    from tests.clips.clips_factory import native_clip

    src = read_native(native_clip(tmp_path / "src", num_frames=4, projection="perspective", frames="img"))
    written = convert_clip(src, tmp_path / fmt / dst, fmt)
    clip = open_clip(tmp_path / fmt / dst if fmt in ("mot", "yolo", "voc") else written,
                     allow_outside=True)  # converted: the frames stay in src/
    assert [(i.role, i.path.name) for i in clip.inputs] == \
        [("annotation", name) for name in annotations] + [("frame image", f"{k:06d}.png") for k in range(4)]
