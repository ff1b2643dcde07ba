"""The fault catalogue: bad configs, command lines, annotations, videos, image folders and result files.

Each entry is data (:class:`tests.faults.harness.Case`): what to write, what to run, the exit code and
the one-line error naming the file or key. The builders reuse the small clips of ``tests/clips``.
Run-time faults (a corrupt cache, a dead worker, a kill) are in ``test_run_faults.py`` and
``test_kill_faults.py``.
"""

from __future__ import annotations

import json
import os
import textwrap
from collections.abc import Callable
from pathlib import Path

from tests.clips import test_clips_bad_input as bad
from tests.clips.clips_factory import native_clip
from tests.faults.harness import Case

CONFIG = """\
name: fault
clips:
  - synthetic: sunny
    seed: 3
    seconds: 2
    size: 320x160
detectors:
  - name: mog2
    params: {processing_width: 320}
trackers:
  - name: paper_kalman
evaluation:
  bootstrap: 20
  warmup_frames: 5
report:
  formats: []
"""


def config(edit: Callable[[str], str] = lambda t: t, name: str = "c.yaml") -> Callable:
    """A builder writing the base config, edited, as ``name``."""
    def build(tmp: Path, mp) -> None:
        (tmp / name).write_text(edit(CONFIG))
    return build


def sub(old: str, new: str) -> Callable:
    """A config builder replacing ``old`` (which must occur) by ``new``."""
    def edit(text: str) -> str:
        assert old in text, old
        return text.replace(old, new, 1)
    return config(edit)


def append(extra: str) -> Callable:
    """A config builder adding top-level YAML."""
    return config(lambda t: t + textwrap.dedent(extra))


def validate(id_: str, build: Callable, where: str, what: str) -> Case:
    return Case(id_, build, ["validate", "{tmp}/c.yaml"], 2, where, what)


def write(name: str, data: bytes | str) -> Callable:
    def build(tmp: Path, mp) -> None:
        path = tmp / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data.encode() if isinstance(data, str) else data)
    return build


def both(*builders: Callable) -> Callable:
    def build(tmp: Path, mp) -> None:
        for b in builders:
            b(tmp, mp)
    return build


def fake_run(status: str = "running", manifest: object | None = None, metrics: bool = True) -> Callable:
    """A folder that looks like a run directory, with the given manifest."""
    def build(tmp: Path, mp) -> None:
        run = tmp / "run"
        run.mkdir()
        doc = manifest if manifest is not None else {
            "config": {"name": "x"}, "config_hash": "0" * 64, "config_source": "c.yaml", "status": status}
        (run / "manifest.json").write_text(doc if isinstance(doc, str) else json.dumps(doc))
        if metrics:
            (run / "metrics.json").write_text('{"schema": 1, "methods": [], "settings": {}}\n')
    return build


def _laughs_yaml(tmp: Path, mp) -> None:
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for k in range(1, 10):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]")
    (tmp / "c.yaml").write_text(CONFIG + "\n".join(lines) + "\n")


def _native_frames(edit: Callable[[Path], None]) -> Callable:
    """A native clip (video frames) whose folder ``edit`` then damages; also a result file for ``evaluate``."""
    def build(tmp: Path, mp) -> None:
        native_clip(tmp, num_frames=6)
        (tmp / "pred.txt").write_text("1,1,2,2,8,8,1,-1,-1,-1\n")
        edit(tmp)
    return build


def _native_images(edit: Callable[[Path], None]) -> Callable:
    """A native clip with an image folder ``frames/`` that ``edit`` then damages."""
    def build(tmp: Path, mp) -> None:
        native_clip(tmp, num_frames=6, frames="frames")
        edit(tmp / "frames")
    return build


def _non_utf8_video(tmp: Path) -> None:
    name = os.fsdecode(b"v-\xfe.mkv")
    (tmp / "frames.mkv").rename(tmp / name)
    doc = json.loads((tmp / "clip.omnibench.json").read_text())
    doc["frames"] = name
    (tmp / "clip.omnibench.json").write_text(json.dumps(doc))


def _non_utf8_folder(tmp: Path, mp) -> None:
    native_clip(tmp / "clip", num_frames=4, frames="frames").parent.rename(tmp / os.fsdecode(b"clip-\xff"))


def _native(edit: Callable[[dict], None]) -> Callable:
    def build(tmp: Path, mp) -> None:
        path = native_clip(tmp, num_frames=6)
        doc = json.loads(path.read_text())
        edit(doc)
        path.write_text(json.dumps(doc, indent=1))
    return build


def _gt_and_pred(rows: str) -> Callable:
    def build(tmp: Path, mp) -> None:
        native_clip(tmp, num_frames=6)
        (tmp / "pred.txt").write_text(rows)
    return build


NATIVE = "{tmp}/clip.omnibench.json"
INSPECT_MOT = ["clips", "inspect", "{tmp}/seq"]
INSPECT_CVAT = ["clips", "inspect", "{tmp}/a.xml"]
INSPECT_COCO = ["clips", "inspect", "{tmp}/c.json"]

CASES: list[Case] = [
    # --- config values (omnibench validate) -------------------------------------------------------------------
    validate("seconds 1e9", sub("seconds: 2", "seconds: 1e9"), r"c\.yaml: clips\[0\]\.seconds", "less than or equal"),
    validate("seconds .inf", sub("seconds: 2", "seconds: .inf"), r"clips\[0\]\.seconds", "finite"),
    validate("seconds .nan", sub("seconds: 2", "seconds: .nan"), r"clips\[0\]\.seconds", "finite"),
    validate("seconds negative", sub("seconds: 2", "seconds: -4"), r"clips\[0\]\.seconds", "greater than 0"),
    validate("fps 1e4", sub("seed: 3", "seed: 3\n    fps: 10000"), r"clips\[0\]\.fps", "less than or equal"),
    validate("fps .inf", sub("seed: 3", "seed: 3\n    fps: .inf"), r"clips\[0\]\.fps", "finite"),
    validate("size 0x0", sub("size: 320x160", 'size: "0x0"'), r"clips\[0\]\.size", "outside 16..8192"),
    validate("size 100000x50", sub("size: 320x160", "size: 100000x50"), r"clips\[0\]\.size", "outside 16..8192"),
    validate("size not WxH", sub("size: 320x160", "size: big"), r"clips\[0\]\.size", "WxH"),
    validate("frames 0", sub("seed: 3", "seed: 3\n    frames: 0"), r"clips\[0\]\.frames", "greater than 0"),
    validate("executor workers 0", append("executor:\n  workers: 0\n"), r"executor\.workers", "greater than or equal"),
    validate("distance bins with .nan", sub("bootstrap: 20", "bootstrap: 20\n  distance_bins_m: [0, .nan, 5]"),
             r"evaluation\.distance_bins_m\[1\]", "finite"),
    validate("distance bins with .inf", sub("bootstrap: 20", "bootstrap: 20\n  distance_bins_m: [0, 5, .inf]"),
             r"evaluation\.distance_bins_m\[2\]", "finite"),
    validate("distance bins decreasing", sub("bootstrap: 20", "bootstrap: 20\n  distance_bins_m: [0, 10, 5]"),
             r"evaluation\.distance_bins_m", "strictly increasing"),
    validate("iou threshold .nan", sub("bootstrap: 20", "bootstrap: 20\n  iou_threshold: .nan"),
             r"evaluation\.iou_threshold", "finite"),
    validate("duplicate top-level key", append("name: again\n"), r"c\.yaml:17$", "duplicate key 'name' (lines 1 and 17"),
    validate("duplicate nested key", sub("warmup_frames: 5", "warmup_frames: 5\n  warmup_frames: 50"),
             r"c\.yaml:15$", "duplicate key 'warmup_frames' (lines 14 and 15"),
    validate("duplicate key in flow mapping", sub("{processing_width: 320}", "{processing_width: 320, processing_width: 640}"),
             r"c\.yaml:9$", "duplicate key 'processing_width'"),
    validate("YAML syntax error", sub("seed: 3", "seed: [3"), r"c\.yaml:\d+$", "YAML syntax error"),
    validate("binary config", write("c.yaml", b"\x89PNG\r\n\x1a\n\xff\xfe\x00"), r"c\.yaml$", "not a text file"),
    validate("config not found", lambda t, m: None, r"c\.yaml$", "not found"),
    validate("config is a list", write("c.yaml", "- a\n- b\n"), r"c\.yaml", "mapping"),
    validate("unknown top-level key", append("evalution: {}\n"), r"evalution", "unknown key"),
    validate("unknown detector", sub("- name: mog2", "- name: mog3"), r"detectors\[0\]", "mog3"),
    validate("detector parameter of the wrong type", sub("processing_width: 320", "processing_width: wide"),
             r"detectors\[0\]\.params", "processing_width"),
    validate("detector parameter .nan", sub("processing_width: 320", "processing_width: 320, var_threshold: .nan"),
             r"detectors\[0\]\.params", "var_threshold"),
    validate("tracker parameter .inf", sub("- name: paper_kalman", "- name: paper_kalman\n    params: {sigma_z: .inf}"),
             r"trackers\[0\]\.params", "sigma_z"),
    validate("tracker of an unknown detector", sub("- name: paper_kalman", "- name: paper_kalman\n    detectors: [nope]"),
             r"trackers\[0\]\.detectors\[0\]", "no detector labelled 'nope'"),
    validate("clip with two sources", sub("seed: 3", "seed: 3\n    path: x.mkv"), r"clips\[0\]", "exactly one"),
    validate("clip manifest not found", sub("- synthetic: sunny", "- manifest: nope.yaml"), r"clips\[0\]\.manifest",
             "file not found"),
    validate("no clips", config(lambda t: t.split("clips:")[0] + "clips: []\ndetectors:" + t.split("detectors:")[1]),
             r"clips", "at least 1"),
    validate("unknown preset", sub("synthetic: sunny", "synthetic: stormy"), r"clips\[0\]\.synthetic", "stormy"),
    validate("YAML alias bomb", _laughs_yaml, r"c\.yaml$", "expands to more than 1000000 values"),
    # --- omnibench run ---------------------------------------------------------------------------------------
    Case("run --workers 0", config(), ["run", "{tmp}/c.yaml", "--workers", "0"], 2, r"run", "--workers", usage=True),
    Case("run --run-dir an existing file", both(config(), write("out.txt", "keep me\n")),
         ["run", "{tmp}/c.yaml", "--run-dir", "{tmp}/out.txt"], 2, r"out\.txt$", "is a file"),
    Case("run --run-dir a non-empty folder", both(config(), write("mine/metrics.json", '{"mine": 1}\n')),
         ["run", "{tmp}/c.yaml", "--run-dir", "{tmp}/mine"], 2, r"mine$", "non-empty folder that is not a run"),
    Case("run --run-dir an existing run", both(config(), fake_run("finished")),
         ["run", "{tmp}/c.yaml", "--run-dir", "{tmp}/run"], 2, r"run$", "already holds a run"),
    Case("run --resume a folder that is not a run", write("notrun/x.txt", "x"), ["run", "--resume", "{tmp}/notrun"], 2,
         r"notrun$", "not a run directory"),
    Case("run --resume a malformed manifest", fake_run(manifest='{"config": {'), ["run", "--resume", "{tmp}/run"], 2,
         r"manifest\.json:1$", "malformed JSON"),
    Case("run --resume a manifest that is a list", fake_run(manifest="[1, 2]"), ["run", "--resume", "{tmp}/run"], 2,
         r"manifest\.json$", "JSON object"),
    Case("run --resume a manifest without its config", fake_run(manifest={"config_hash": "x", "config_source": "c"}),
         ["run", "--resume", "{tmp}/run"], 2, r"manifest\.json$", "config: missing"),
    Case("run --resume a manifest with an unknown key", fake_run(manifest={
        "config": {}, "config_hash": "x", "config_source": "c", "shell": "rm -rf /"}),
         ["run", "--resume", "{tmp}/run"], 2, r"manifest\.json$", "unknown key 'shell'"),
    Case("run --resume a manifest with an invalid config", fake_run(manifest={
        "config": {"clips": []}, "config_hash": "x", "config_source": "c.yaml"}),
         ["run", "--resume", "{tmp}/run"], 2, r"clips", "at least 1"),
    Case("run a config and --resume", both(config(), fake_run()), ["run", "{tmp}/c.yaml", "--resume", "{tmp}/run"], 2,
         r"--resume", "not both"),
    Case("run --executor unknown", config(), ["run", "{tmp}/c.yaml", "--executor", "slurm"], 2, r"--executor",
         "unknown executor 'slurm'"),
    Case("run without a config", lambda t, m: None, ["run"], 2, r"^run", "give a CONFIG"),
    Case("run an invalid config writes nothing", sub("seconds: 2", "seconds: 1e9"), ["run", "{tmp}/c.yaml"], 2,
         r"clips\[0\]\.seconds", "less than or equal"),
    # --- omnibench generate ----------------------------------------------------------------------------------
    Case("generate --seconds 1e9", lambda t, m: None, ["generate", "sunny", "--out", "{tmp}/g", "--seconds", "1e9"], 2,
         r"--seconds", "must be in (0, 3600]"),
    Case("generate --seconds inf", lambda t, m: None, ["generate", "sunny", "--out", "{tmp}/g", "--seconds", "inf"], 2,
         r"--seconds", "must be in"),
    Case("generate --fps 0", lambda t, m: None, ["generate", "sunny", "--out", "{tmp}/g", "--fps", "0"], 2, r"--fps",
         "must be positive"),
    Case("generate --fps 1e6", lambda t, m: None, ["generate", "sunny", "--out", "{tmp}/g", "--fps", "1e6"], 2,
         r"--fps", "must be in (0, 240]"),
    Case("generate --size 0x0", lambda t, m: None, ["generate", "sunny", "--out", "{tmp}/g", "--size", "0x0"], 2,
         r"--size", "outside 16..8192"),
    Case("generate an unknown preset", lambda t, m: None, ["generate", "stormy", "--out", "{tmp}/g"], 2, r"stormy", ""),
    # --- reading runs: check, report, baseline, compare --------------------------------------------------------
    Case("check an unfinished run", both(fake_run("running"), write("b.json", "{}")),
         ["check", "{tmp}/run", "--baseline", "{tmp}/b.json"], 2, r"run|b\.json", ""),
    Case("check a folder that is not a run", write("notrun/x.txt", "x"),
         ["check", "{tmp}/notrun", "--baseline", "{tmp}/notrun/x.txt"], 2, r"notrun", ""),
    Case("report a folder that is not a run", write("notrun/x.txt", "x"), ["report", "{tmp}/notrun"], 2, r"notrun$",
         "not a run directory"),
    Case("report a run without metrics", fake_run("interrupted", metrics=False), ["report", "{tmp}/run"], 2, r"run$",
         "no metrics.json"),
    Case("baseline of a run without metrics", fake_run("running", metrics=False),
         ["baseline", "{tmp}/run", "--out", "{tmp}/b.json"], 2, r"run$", "no metrics.json"),
    # --- native annotations ----------------------------------------------------------------------------------
    Case("native malformed JSON", lambda t, m: bad._bad_json(t), ["clips", "inspect", NATIVE], 2,
         r"clip\.omnibench\.json:4$", "malformed JSON"),
    Case("native negative box", _native(lambda d: bad._row(d, 4, "w", -3.0)), ["clips", "inspect", NATIVE], 2,
         r"objects\.rows\[4\] \(frame 2\)", "negative width"),
    Case("native NaN box", _native(lambda d: bad._row(d, 2, "y", float("nan"))), ["clips", "inspect", NATIVE], 2,
         r"objects\.rows\[2\]", "NaN"),
    Case("native frames missing", _native(lambda d: d.update(frames="nope.mkv")), ["clips", "inspect", NATIVE], 2,
         r"nope\.mkv", "frames not found"),
    Case("native frame count mismatch", _native(lambda d: d["info"].update(num_frames=8)), ["clips", "inspect", NATIVE],
         2, r"frames\.mkv", "frame count mismatch"),
    # --- MOTChallenge ----------------------------------------------------------------------------------------
    Case("MOT box outside the image", lambda t, m: bad._mot(t, [bad._OK, "2,1,99999,2,3,4,1,1,1"]), INSPECT_MOT, 2,
         r"gt\.txt:2", "outside"),
    Case("MOT non-numeric field", lambda t, m: bad._mot(t, [bad._OK, "3,1,5,x,3,4,1,1,1"]), INSPECT_MOT, 2,
         r"gt\.txt:2", "'x' is not a number"),
    Case("MOT short line", lambda t, m: bad._mot(t, [bad._OK, "2,1,5,5"]), INSPECT_MOT, 2, r"gt\.txt:2",
         "malformed line"),
    Case("MOT frame beyond the sequence", lambda t, m: bad._mot(t, [bad._OK, "9,1,1,2,3,4,1,1,1"]), INSPECT_MOT, 2,
         r"gt\.txt:2", "outside the clip"),
    # --- CVAT XML --------------------------------------------------------------------------------------------
    Case("CVAT DOCTYPE", lambda t, m: bad._cvat_raw(t, '<?xml version="1.0"?>\n<!DOCTYPE annotations>\n'
                                                      "<annotations></annotations>\n"), INSPECT_CVAT, 2,
         r"a\.xml:2$", "DOCTYPE or entity declaration"),
    Case("CVAT billion laughs", lambda t, m: bad._cvat_raw(t, bad._LAUGHS), INSPECT_CVAT, 2, r"a\.xml:\d+$",
         "DOCTYPE or entity declaration"),
    Case("CVAT larger than the limit", lambda t, m: bad._cvat_oversized(t, m), INSPECT_CVAT, 2, r"a\.xml$",
         "MiB an annotation file may have"),
    Case("CVAT empty file", lambda t, m: bad._cvat_raw(t, ""), INSPECT_CVAT, 2, r"a\.xml:1$", "malformed XML"),
    Case("CVAT negative box", lambda t, m: bad._cvat(
        t, '<track id="1" label="car">\n<box frame="1" outside="0" xtl="9" ytl="1" xbr="2" ybr="5"/>\n</track>'),
         INSPECT_CVAT, 2, r"a\.xml:6", "negative width"),
    Case("CVAT box outside the image", lambda t, m: bad._cvat(
        t, '<track id="1" label="car">\n<box frame="1" outside="0" xtl="900" ytl="1" xbr="990" ybr="5"/>\n</track>'),
         INSPECT_CVAT, 2, r"a\.xml:6", "outside"),
    # --- COCO JSON -------------------------------------------------------------------------------------------
    Case("COCO bad bbox", lambda t, m: bad._coco(t, lambda d: d["annotations"][1].update(bbox=[1, 2, "w", 4])),
         INSPECT_COCO, 2, r"c\.json: annotations\[1\]", "bbox must be"),
    Case("COCO bbox outside the image", lambda t, m: bad._coco(t, lambda d: d["annotations"][1].update(
        bbox=[500, 2, 4, 4])), INSPECT_COCO, 2, r"c\.json: annotations\[1\]", "outside"),
    Case("COCO malformed JSON", both(lambda t, m: bad._coco(t, lambda d: None), write("c.json", '{"images": [')),
         INSPECT_COCO, 2, r"c\.json:1$", "malformed JSON"),
    # --- videos and image folders ----------------------------------------------------------------------------
    Case("video of random bytes", _native_frames(lambda t: (t / "frames.mkv").write_bytes(bytes(range(256)) * 16)),
         ["clips", "inspect", NATIVE], 2, r"frames\.mkv", ""),
    Case("empty video file", _native_frames(lambda t: (t / "frames.mkv").write_bytes(b"")), ["clips", "inspect", NATIVE],
         2, r"frames\.mkv", ""),
    Case("image folder missing a frame", _native_images(lambda f: (f / "000002.png").unlink()),
         ["clips", "inspect", NATIVE], 2, r"frames", "frame"),
    Case("video with a non-UTF-8 name", _native_frames(_non_utf8_video), ["clips", "inspect", NATIVE], 2, r"v-",
         "UTF-8", subprocess=True),
    Case("clip folder with a non-UTF-8 name is read", _non_utf8_folder,
         ["clips", "inspect", "{tmp}/" + os.fsdecode(b"clip-\xff") + "/clip.omnibench.json"], 0, subprocess=True),
    # --- omnibench evaluate ----------------------------------------------------------------------------------
    Case("pred rows past the last frame", _gt_and_pred("1,1,2,2,8,8,1,-1,-1,-1\n40,1,2,2,8,8,1,-1,-1,-1\n"),
         ["evaluate", "--gt", NATIVE, "--pred", "{tmp}/pred.txt"], 2, r"pred\.txt$", "past the clip's last frame"),
    Case("pred box outside the image is scored (a false positive, as in run)",
         _gt_and_pred("1,1,2,5000,8,8,1,-1,-1,-1\n"), ["evaluate", "--gt", NATIVE, "--pred", "{tmp}/pred.txt"], 0),
    Case("pred malformed line", _gt_and_pred("1,1,2,2,8,8,1,-1,-1,-1\n1,2,3\n"),
         ["evaluate", "--gt", NATIVE, "--pred", "{tmp}/pred.txt"], 2, r"pred\.txt:2", "malformed line"),
    Case("pred not found", lambda t, m: native_clip(t, num_frames=6), ["evaluate", "--gt", NATIVE, "--pred",
                                                                        "{tmp}/nope.txt"], 2, r"nope\.txt", "not found"),
    Case("gt not found", write("pred.txt", "1,1,2,2,8,8,1,-1,-1,-1\n"),
         ["evaluate", "--gt", "{tmp}/nope.json", "--pred", "{tmp}/pred.txt"], 2, r"nope\.json", "not found"),
]
