"""Bounds on every number, exact ids and flags validated by type (docs/guarantees.md, Bounds; docs/config.md).

* Cases of the fault catalogue's contract (:mod:`tests.faults.harness`) for the config, the command line and
  the annotation and result readers: each refused in one line naming the file or key, nothing written.
* A walk over the config's JSON Schema: every number (and every bounded string) at its limit passes
  ``validate`` and the checks the run makes before its first job (``validate_mapping``, the resumed config,
  ``clip_refs``, ``build_plan``, the worker count); just past its limit ``validate`` refuses it in one line
  naming the key. No run is started.
* Ids kept exact: MOTChallenge ids that differ only above 32 or 53 bits stay distinct tracks (ground truth and
  predictions, known answers of CLEAR-MOT), native tables keep them, ids past 64 bits are refused.
"""

from __future__ import annotations

import copy
import json
import math
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml

from omnibench.clips.limits import MAX_TRACK_ID
from omnibench.config import json_schema, validate_mapping
from omnibench.errors import OmnibenchError
from tests.clips import test_clips_bad_input as bad
from tests.clips.clips_factory import native_clip
from tests.faults.cases import _native, append, both, sub, validate, write
from tests.faults.harness import Case, check_outcome, run_case, run_cli

# --- builders -------------------------------------------------------------------------------------------------


def _mot(lines: list[str], seqinfo: dict[str, str] | None = None) -> Callable:
    """A MOT sequence ``seq/`` (5 frames of 64x32) with these ground-truth lines and seqinfo.ini keys changed."""
    def build(tmp: Path, mp) -> None:
        bad._mot(tmp, lines)
        if seqinfo is not None:
            keys = {"name": "s", "frameRate": "10", "seqLength": "5", "imWidth": "64", "imHeight": "32", **seqinfo}
            (tmp / "seq" / "seqinfo.ini").write_text("[Sequence]\n" + "".join(f"{k}={v}\n" for k, v in keys.items()
                                                                             if v is not None))
    return build


def _coco(edit: Callable[[dict], None]) -> Callable:
    return lambda tmp, mp: bad._coco(tmp, edit)


def _ann(k: int, **values: Any) -> Callable[[dict], None]:
    return lambda d: d["annotations"][k].update(values)


def _voc(xmax: str) -> Callable:
    def build(tmp: Path, mp) -> None:
        from tests.clips.clips_factory import write_images

        write_images(tmp / "voc" / "JPEGImages", 2, (32, 16))
        (tmp / "voc" / "Annotations").mkdir(parents=True)
        for i in range(2):
            (tmp / "voc" / "Annotations" / f"{i:06d}.xml").write_text(
                "<annotation>\n<size><width>32</width><height>16</height><depth>3</depth></size>\n"
                f"<object><name>car</name><bndbox><xmin>1</xmin><ymin>1</ymin><xmax>{xmax}</xmax><ymax>8</ymax>"
                "</bndbox></object>\n</annotation>\n")
    return build


def _gt_pred(pred: str, gt: str = "1,1,10,10,8,8,1,1,1\n") -> Callable:
    return both(write("gt.txt", gt), write("pred.txt", pred))


def _manifest(clip_id: str) -> Callable:
    def build(tmp: Path, mp) -> None:
        native_clip(tmp / "data", num_frames=6)
        (tmp / "m.yaml").write_text(yaml.safe_dump({
            "id": clip_id, "data_source": "test", "format": "native", "path": "data", "projection": "equirect",
            "exhaustive": True}))
    return build


ROW = "{f},{i},10,10,8,8,1,1,1"
INSPECT_MOT = ["clips", "inspect", "{tmp}/seq"]
INSPECT_COCO = ["clips", "inspect", "{tmp}/c.json"]
NATIVE = ["clips", "inspect", "{tmp}/clip.omnibench.json"]
EVALUATE = ["evaluate", "--gt", "{tmp}/gt.txt", "--pred", "{tmp}/pred.txt", "--size", "64x32"]
PRED = "1,1,10,10,8,8,1,-1,-1,-1\n"
ROBUST = "robustness:\n  calibration: {synthetic: sunny, seed: 900, seconds: 2, size: 320x160}\n"

CASES: list[Case] = [
    # --- config: numbers past their bounds, booleans and bytes for numbers -----------------------------------
    validate("bootstrap 1e9", sub("bootstrap: 20", "bootstrap: 1000000000"), r"c\.yaml: evaluation\.bootstrap$",
             "less than or equal to 100000"),
    validate("clip seed negative", sub("seed: 3", "seed: -1"), r"clips\[0\]\.seed$", "greater than or equal to 0"),
    validate("clip seed past 32 bits", sub("seed: 3", "seed: 4294967296"), r"clips\[0\]\.seed$", "4294967295"),
    validate("evaluation seed negative", sub("bootstrap: 20", "bootstrap: 20\n  seed: -5"), r"evaluation\.seed$",
             "greater than or equal to 0"),
    validate("sweep seed negative", append("sweep:\n  mog2:\n    sample: random\n    points: 2\n    seed: -1\n"
                                           "    space: {var_threshold: {low: 8, high: 32}}\n"),
             r"sweep\.mog2\.seed$", "greater than or equal to 0"),
    validate("calibration seed negative", append(ROBUST.replace("seed: 900", "seed: -2")),
             r"robustness\.calibration\.seed$", "greater than or equal to 0"),
    validate("seconds: true", sub("seconds: 2", "seconds: true"), r"clips\[0\]\.seconds$", "expected a number"),
    validate("seed: true", sub("seed: 3", "seed: true"), r"clips\[0\]\.seed$", "expected a number"),
    validate("warmup_frames: false", sub("warmup_frames: 5", "warmup_frames: false"), r"evaluation\.warmup_frames$",
             "expected a number"),
    validate("rescore: 1", append("robustness: {rescore: 1}\n"), r"robustness\.rescore$", "valid boolean"),
    validate("group_rule: 0", sub("bootstrap: 20", "bootstrap: 20\n  group_rule: 0"), r"evaluation\.group_rule$",
             "valid boolean"),
    validate("binary-tagged seconds", sub("seconds: 2", "seconds: !!binary MTIz"), r"c\.yaml:5$", "!!binary"),
    validate("binary-tagged name", sub("name: fault", "name: !!binary ZmF1bHQ="), r"c\.yaml:1$", "!!binary"),
    validate("binary-tagged detector parameter", sub("processing_width: 320", "processing_width: !!binary MzIw"),
             r"c\.yaml:9$", "!!binary"),
    validate("warmup_frames past 1e7", sub("warmup_frames: 5", "warmup_frames: 10000001"),
             r"evaluation\.warmup_frames$", "10000000"),
    validate("timing warm-up past 1e7", sub("bootstrap: 20", "bootstrap: 20\n  timing_warmup_frames: 99999999999"),
             r"evaluation\.timing_warmup_frames$", "10000000"),
    validate("gt margin 1e308", sub("bootstrap: 20", "bootstrap: 20\n  gt_margin_px: 1.0e+308"),
             r"evaluation\.gt_margin_px$", "less than or equal"),
    validate("distance threshold 1e300", sub("bootstrap: 20", "bootstrap: 20\n  distance_threshold_px: 1.0e+300"),
             r"evaluation\.distance_threshold_px$", "less than or equal"),
    validate("distance bin past 1e5 m", sub("bootstrap: 20", "bootstrap: 20\n  distance_bins_m: [0, 5, 1.0e+9]"),
             r"evaluation\.distance_bins_m\[2\]$", "less than or equal"),
    validate("2000 distance bins", sub("bootstrap: 20", "bootstrap: 20\n  distance_bins_m: ["
                                        + ", ".join(str(k) for k in range(2000)) + "]"),
             r"evaluation\.distance_bins_m$", "at most 1000"),
    validate("workers past a C int", append("executor: {workers: 99999999999}\n"), r"executor\.workers$", "1024"),
    validate("chunk frames past 1e7", append("executor: {chunk_frames: 100000000}\n"), r"executor\.chunk_frames$",
             "10000000"),
    validate("a clip in more than 10000 chunks", both(sub("seconds: 2", "seconds: 3600"),
                                                      lambda t, m: (t / "c.yaml").write_text(
                                                          (t / "c.yaml").read_text() + "executor: {chunk_frames: 1}\n")),
             r"executor\.chunk_frames$", "more than the 10000"),
    validate("size 16x16 the generator refuses", sub("size: 320x160", "size: 16x16"), r"clips\[0\]\.size$", "2:1"),
    validate("size 32x16 below the generator's 64", sub("size: 320x160", "size: 32x16"), r"clips\[0\]\.size$",
             "greater than or equal to 64"),
    validate("sweep of 1000 points", append("sweep:\n  mog2:\n    sample: random\n    points: 1000\n"
                                            "    space: {var_threshold: {low: 8, high: 32}}\n"),
             r"sweep\.mog2\.points$", "512"),
    validate("detector parameter past a C int", sub("processing_width: 320", "processing_width: 320, history: "
                                                    "99999999999"), r"detectors\[0\]\.params\.history$", "2147483647"),
    validate("detector flag 1", sub("processing_width: 320", "processing_width: 320, detect_shadows: 1"),
             r"detectors\[0\]\.params\.detect_shadows$", "valid boolean"),
    validate("tracker parameter true", sub("- name: paper_kalman", "- name: paper_kalman\n    params: {gate_px: true}"),
             r"trackers\[0\]\.params\.gate_px$", "expected a number"),
    # --- config: labels, names and clip ids -------------------------------------------------------------------
    validate("tracker label of 300 characters", sub("- name: paper_kalman", "- name: paper_kalman\n    label: " + "t" * 300),
             r"trackers\[0\]\.label$", "at most 120 characters"),
    validate("detector label with a newline", sub("- name: mog2", '- name: mog2\n    label: "a\\nb"'),
             r"detectors\[0\]\.label$", "control character"),
    validate("tracker label of wide characters", sub("- name: paper_kalman", "- name: paper_kalman\n    label: "
                                                     + "\U0001d400" * 60),
             r"trackers\[0\]\.label$", "200 bytes"),
    validate("config name of 300 characters", sub("name: fault", "name: " + "n" * 300), r"c\.yaml: name$",
             "at most 120 characters"),
    validate("clip id with NUL", sub("seed: 3", 'seed: 3\n    id: "a\\0b"'), r"clips\[0\]\.id$", "control character"),
    validate("clip id with a newline", sub("seed: 3", 'seed: 3\n    id: "a\\nb"'), r"clips\[0\]\.id$",
             "control character"),
    validate("empty clip id", sub("seed: 3", 'seed: 3\n    id: ""'), r"clips\[0\]\.id$", "at least 1"),
    # --- run agrees with validate: refused before anything is written -----------------------------------------
    Case("run a negative seed", sub("seed: 3", "seed: -1"), ["run", "{tmp}/c.yaml"], 2, r"clips\[0\]\.seed$",
         "greater than or equal to 0"),
    Case("run a tracker label too long for a file name", sub("- name: paper_kalman",
                                                             "- name: paper_kalman\n    label: " + "t" * 300),
         ["run", "{tmp}/c.yaml"], 2, r"trackers\[0\]\.label$", "at most 120"),
    Case("run bootstrap 1e9", sub("bootstrap: 20", "bootstrap: 1000000000"), ["run", "{tmp}/c.yaml"], 2,
         r"evaluation\.bootstrap$", "100000"),
    # --- command-line options -----------------------------------------------------------------------------------
    Case("run --workers past a C int", sub("seed: 3", "seed: 3"), ["run", "{tmp}/c.yaml", "--workers", "99999999999"],
         2, r"run", "--workers", usage=True),
    Case("sweep --workers 1025", sub("seed: 3", "seed: 3"), ["sweep", "{tmp}/c.yaml", "--workers", "1025"], 2,
         r"sweep", "--workers", usage=True),
    Case("generate --seed -1", lambda t, m: None, ["generate", "sunny", "--out", "{tmp}/g", "--seed", "-1"], 2,
         r"generate", "--seed", usage=True),
    Case("generate --seed past 32 bits", lambda t, m: None,
         ["generate", "sunny", "--out", "{tmp}/g", "--seed", "4294967296"], 2, r"generate", "--seed", usage=True),
    Case("generate-sheet --frames 0", lambda t, m: None, ["generate-sheet", "--out", "{tmp}/s.png", "--frames", "0"],
         2, r"generate-sheet", "--frames", usage=True),
    Case("generate-sheet --frames 1e6", lambda t, m: None,
         ["generate-sheet", "--out", "{tmp}/s.png", "--frames", "1000000"], 2, r"generate-sheet", "--frames",
         usage=True),
    Case("generate-sheet --seconds nan", lambda t, m: None, ["generate-sheet", "--out", "{tmp}/s.png", "--seconds",
                                                             "nan"], 2, r"--seconds$", "must be in (0, 3600]"),
    Case("generate-summary a seed past 32 bits", lambda t, m: None, ["generate-summary", "sunny:99999999999999999999"],
         2, r"sunny:9+$", "largest seed"),
    Case("generate-summary a non-ASCII seed", lambda t, m: None, ["generate-summary", "sunny:\u00b2"], 2, r"sunny:",
         "PRESET_OR_SCENE:SEED"),
    Case("render --start past the frame range", lambda t, m: None,
         ["render", "{tmp}/run", "--clip", "c", "--detector", "d", "--out", "{tmp}/o.mp4", "--start", "99999999999"],
         2, r"render", "--start", usage=True),
    Case("tracker-head-on --runs 1e9", lambda t, m: None, ["tracker-head-on", "--runs", "1000000000"], 2,
         r"tracker-head-on", "--runs", usage=True),
    Case("tracker-head-on --gate-px nan", lambda t, m: None, ["tracker-head-on", "--gate-px", "nan"], 2,
         r"tracker-head-on", "--gate-px", usage=True),
    Case("evaluate --fps 0", _gt_pred(PRED), [*EVALUATE, "--fps", "0"], 2, r"--fps$", "(0, 10000]"),
    Case("evaluate --fps nan", _gt_pred(PRED), [*EVALUATE, "--fps", "nan"], 2, r"--fps$", "(0, 10000]"),
    Case("evaluate --fps inf", _gt_pred(PRED), [*EVALUATE, "--fps", "inf"], 2, r"--fps$", "(0, 10000]"),
    Case("evaluate --fps negative", _gt_pred(PRED), [*EVALUATE, "--fps=-30"], 2, r"--fps$", "(0, 10000]"),
    Case("evaluate --size 0x0", _gt_pred(PRED), [*EVALUATE[:-1], "0x0"], 2, r"--size$", "1 to 65536"),
    Case("evaluate --warmup past 1e7", _gt_pred(PRED), [*EVALUATE, "--warmup", "99999999999"], 2, r"evaluate",
         "--warmup", usage=True),
    Case("clips add --fps nan", lambda t, m: native_clip(t, num_frames=6),
         ["clips", "add", "{tmp}/clip.omnibench.json", "--frames", "{tmp}/frames.mkv", "--out", "{tmp}/m.yaml",
          "--fps", "nan"], 2, r"clips add", "--fps", usage=True),
    Case("clips add --id with a newline", lambda t, m: native_clip(t, num_frames=6),
         ["clips", "add", "{tmp}/clip.omnibench.json", "--frames", "{tmp}/frames.mkv", "--out", "{tmp}/m.yaml",
          "--id", "a\nb"], 2, r"--id$", "control character"),
    # --- MOTChallenge: seqinfo.ini and ids ----------------------------------------------------------------------
    Case("MOT frameRate=nan", _mot([bad._OK], {"frameRate": "nan"}), INSPECT_MOT, 2, r"seqinfo\.ini: frameRate$",
         "(0, 10000]"),
    Case("MOT frameRate negative", _mot([bad._OK], {"frameRate": "-25"}), INSPECT_MOT, 2,
         r"seqinfo\.ini: frameRate$", "(0, 10000]"),
    Case("MOT frameRate=0", _mot([bad._OK], {"frameRate": "0"}), INSPECT_MOT, 2, r"seqinfo\.ini: frameRate$",
         "(0, 10000]"),
    Case("MOT frameRate=inf", _mot([bad._OK], {"frameRate": "inf"}), INSPECT_MOT, 2, r"seqinfo\.ini: frameRate$",
         "(0, 10000]"),
    Case("MOT seqLength=nan", _mot([bad._OK], {"seqLength": "nan"}), INSPECT_MOT, 2, r"seqinfo\.ini: seqLength$",
         "whole number"),
    Case("MOT seqLength=2.5", _mot([bad._OK], {"seqLength": "2.5"}), INSPECT_MOT, 2, r"seqinfo\.ini: seqLength$",
         "whole number"),
    Case("MOT imWidth contradicting the images", _mot([bad._OK], {"imWidth": "1920"}), INSPECT_MOT, 2,
         r"seqinfo\.ini: imWidth$", "contradicts the frames, which are 64x32"),
    Case("MOT imHeight not a number", _mot([bad._OK], {"imHeight": "tall"}), INSPECT_MOT, 2,
         r"seqinfo\.ini: imHeight$", "not a number"),
    Case("MOT name with a NUL", _mot([bad._OK], {"name": "a\x00b"}), INSPECT_MOT, 2, r"seqinfo\.ini: name$",
         "control character"),
    Case("MOT negative track id", _mot([bad._OK, "2,-5,1,2,3,4,1,1,1"]), INSPECT_MOT, 2, r"gt\.txt:2$", "negative"),
    Case("MOT track id 2**70", _mot([bad._OK, f"2,{2**70},1,2,3,4,1,1,1"]), INSPECT_MOT, 2, r"gt\.txt:2$",
         "64-bit"),
    Case("MOT track id 2**63", _mot([bad._OK, f"2,{2**63},1,2,3,4,1,1,1"]), INSPECT_MOT, 2, r"gt\.txt:2$",
         "64-bit range"),
    Case("MOT track id 1e400", _mot([bad._OK, "2,1e400,1,2,3,4,1,1,1"]), INSPECT_MOT, 2, r"gt\.txt:2$", "64-bit"),
    Case("MOT frame past 32 bits", _mot([bad._OK, "4294967297,1,1,2,3,4,1,1,1"]), INSPECT_MOT, 2, r"gt\.txt:2$",
         "largest frame number"),
    Case("MOT box 1e308 wide", _mot([bad._OK, "2,2,1,2,1e308,4,1,1,1"]), INSPECT_MOT, 2, r"gt\.txt:2$",
         "past 1e+06 px"),
    # --- COCO: flags and ids by type, box sizes -----------------------------------------------------------------
    Case('COCO iscrowd "0"', _coco(_ann(1, iscrowd="0")), INSPECT_COCO, 2, r"c\.json: annotations\[1\]",
         "iscrowd must be 0 or 1"),
    Case("COCO iscrowd 2", _coco(_ann(0, iscrowd=2)), INSPECT_COCO, 2, r"c\.json: annotations\[0\]",
         "iscrowd must be 0 or 1"),
    Case("COCO ignore 0.5", _coco(_ann(1, ignore=0.5)), INSPECT_COCO, 2, r"c\.json: annotations\[1\]",
         "ignore must be 0 or 1"),
    Case('COCO track_id "7"', _coco(_ann(1, track_id="7")), INSPECT_COCO, 2, r"c\.json: annotations\[1\]",
         "track_id must be an integer"),
    Case("COCO track_id 1.5", _coco(_ann(1, track_id=1.5)), INSPECT_COCO, 2, r"c\.json: annotations\[1\]",
         "track_id must be an integer"),
    Case("COCO negative track_id", _coco(lambda d: [a.update(track_id=-3) for a in d["annotations"]]), INSPECT_COCO,
         2, r"c\.json: annotations\[0\]", "negative"),
    Case("COCO visibility true", _coco(_ann(0, visibility=True)), INSPECT_COCO, 2, r"c\.json: annotations\[0\]",
         "visibility must be a number"),
    Case("COCO box 1e308 wide", _coco(_ann(1, bbox=[1, 1, 1e308, 4])), INSPECT_COCO, 2,
         r"c\.json: annotations\[1\]", "past 1e+06 px"),
    Case("COCO info.fps Infinity", _coco(lambda d: d["info"].update(fps=math.inf)), INSPECT_COCO, 2,
         r"c\.json: info\.fps$", "positive number"),
    Case("COCO image width true", _coco(lambda d: [i.update(width=True) for i in d["images"]]), INSPECT_COCO, 2,
         r"c\.json: images$", "integers"),
    # --- VOC, native, manifests ---------------------------------------------------------------------------------
    Case("VOC box 1e308 wide", _voc("1e308"), ["clips", "inspect", "{tmp}/voc"], 2, r"000000\.xml:\d+$",
         "past 1e+06 px"),
    Case("native negative track id", _native(lambda d: bad._row(d, 2, "track_id", -4)), NATIVE, 2,
         r"objects\.rows\[2\]", "negative"),
    Case("native track id 2**70", _native(lambda d: bad._row(d, 2, "track_id", 2**70)), NATIVE, 2,
         r"objects\.rows\[2\]", "64-bit"),
    Case("native box 1e308 wide", _native(lambda d: bad._row(d, 2, "w", 1e308)), NATIVE, 2, r"objects\.rows\[2\]",
         "past 1e+06 px"),
    Case("native clip id with a newline", _native(lambda d: d["info"].update(clip_id="a\nb")), NATIVE, 2,
         r"clip\.omnibench\.json: clip id$", "control character"),
    Case("native fps 0", _native(lambda d: d["info"].update(fps=0)), NATIVE, 2, r"clip\.omnibench\.json",
         ""),
    Case("manifest id with a NUL", _manifest("a\x00b"), ["clips", "inspect", "{tmp}/m.yaml"], 2, r"m\.yaml: id$",
         "control character"),
    # --- evaluate: prediction ids -------------------------------------------------------------------------------
    Case("pred id 2**64", _gt_pred(f"1,{2**64},10,10,8,8,1,-1,-1,-1\n"), EVALUATE, 2, r"pred\.txt:1$", "64-bit"),
    Case("pred negative id", _gt_pred("1,3,10,10,8,8,1,-1,-1,-1\n2,-7,10,10,8,8,1,-1,-1,-1\n"), EVALUATE, 2,
         r"pred\.txt:2$", "negative"),
    Case("pred box 1e308 wide", _gt_pred("1,1,10,10,1e308,8,1,-1,-1,-1\n"), EVALUATE, 2, r"pred\.txt:1$",
         "past 1e+06 px"),
    Case("pred frame past 32 bits wraps no more", _gt_pred("4294967297,1,10,10,8,8,1,-1,-1,-1\n"), EVALUATE, 2,
         r"pred\.txt:1$", "largest frame number"),
]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bound(case: Case, tmp_path, monkeypatch, capsys):
    run_case(case, tmp_path, monkeypatch, capsys)


def test_case_ids_are_unique():
    assert len({c.id for c in CASES}) == len(CASES)


# --- validate and run agree on every bound of the config's schema ---------------------------------------------

#: The config the schema walk edits (as a mapping): every section that holds a number, each valid.
BASE: dict[str, Any] = {
    "name": "bounds",
    "clips": [{"synthetic": "sunny", "seed": 3, "seconds": 2, "size": "320x160"}],
    "detectors": [{"name": "mog2", "params": {"processing_width": 320}}, {"name": "frame_difference"}],
    "trackers": [{"name": "paper_kalman"}],
    "evaluation": {"bootstrap": 20, "warmup_frames": 5},
    "report": {"formats": []},
    "executor": {"kind": "local"},
    "sweep": {"mog2": {"sample": "random", "points": 2, "space": {"var_threshold": {"low": 8, "high": 32}}}},
    "robustness": {"calibration": {"synthetic": "sunny", "seed": 900, "seconds": 2, "size": "320x160"}},
    "classifiers": [{"name": "s2_svm", "label": "mog2_svm", "detector": "mog2", "params": {"c": 1.0, "gamma": 0.25},
                     "train": [{"synthetic": "sunny", "seed": 901, "seconds": 2, "size": "320x160"}],
                     "test": [{"synthetic": "sunny", "seed": 902, "seconds": 2, "size": "320x160"}]}],
}
#: Where a wildcard of the schema (a mapping's values) lands in BASE.
KEYS = {"sweep": "mog2", "space": "var_threshold"}
#: Numbers whose bounds are not the config's own: a sampled range's ends are bounded by the swept parameter.
UNBOUNDED = {"sweep.*.space.*.low", "sweep.*.space.*.high"}


def _resolve(schema: dict[str, Any], node: dict[str, Any]) -> Iterator[dict[str, Any]]:
    """The alternatives of a schema node, ``$ref`` followed and ``anyOf`` flattened (``null`` left out)."""
    if "$ref" in node:
        yield from _resolve(schema, schema["$defs"][node["$ref"].rsplit("/", 1)[-1]])
    elif "anyOf" in node:
        for alternative in node["anyOf"]:
            yield from _resolve(schema, alternative)
    elif node.get("type") != "null":
        yield node


def bounded_fields(schema: dict[str, Any]) -> list[tuple[str, tuple[Any, ...], dict[str, Any]]]:
    """Every number and bounded string of the config schema: (schema path, its place in BASE, its schema node)."""
    out: list[tuple[str, tuple[Any, ...], dict[str, Any]]] = []

    def walk(node: dict[str, Any], name: str, place: tuple[Any, ...]) -> None:
        for alt in _resolve(schema, node):
            kind = alt.get("type")
            if kind in ("integer", "number") or (kind == "string" and "maxLength" in alt):
                out.append((name, place, alt))
            for key, child in alt.get("properties", {}).items():
                walk(child, f"{name}.{key}" if name else key, (*place, key))
            extra = alt.get("additionalProperties")
            if isinstance(extra, dict) and place and place[-1] in KEYS:
                walk(extra, f"{name}.*", (*place, KEYS[place[-1]]))
            if kind == "array" and isinstance(alt.get("items"), dict):
                index = len(BASE["detectors"]) - 1 if place == ("detectors",) else 0
                walk(alt["items"], f"{name}[]", (*place, index))

    walk(schema, "", ())
    return out


FIELDS = bounded_fields(json_schema())


def _limits(node: dict[str, Any]) -> list[tuple[Any, Any]]:
    """(a value at the limit, a value just past it) for each bound of a schema node."""
    if node["type"] == "string":
        return [("a" * node["maxLength"], "a" * (node["maxLength"] + 1))] + (
            [("a" * node["minLength"], "a" * (node["minLength"] - 1))] if node.get("minLength") else [])
    integer = node["type"] == "integer"
    out = []
    for key, outward in (("minimum", -1), ("maximum", 1)):
        if key in node:
            bound = node[key]
            out.append((bound, bound + outward if integer else math.nextafter(bound, outward * math.inf)))
    for key, inward in (("exclusiveMinimum", 1), ("exclusiveMaximum", -1)):
        if key in node:
            bound = node[key]
            out.append((bound + inward if integer else math.nextafter(bound, inward * math.inf), bound))
    return out


def _place_value(place: tuple[Any, ...], value: Any) -> tuple[dict[str, Any], str]:
    """BASE with ``value`` at ``place``, and the key an error about it names.

    An edge of ``distance_bins_m`` (increasing) is set as the first edge when it is a lower limit and as the
    last one of ``[0, value]`` when it is an upper limit.
    """
    raw = copy.deepcopy(BASE)
    parent: Any = raw
    for key in place[:-1]:
        if isinstance(parent, dict) and key not in parent:
            parent[key] = {}
        parent = parent[key]
    if place[-2:-1] == ("distance_bins_m",):
        edges, index = ([value, 5.0, 10.0], 0) if value <= 0 else ([0.0, value], 1)
        grand: Any = raw
        for key in place[:-2]:
            grand = grand[key]
        grand["distance_bins_m"] = edges
        return raw, f"{_key(place[:-1])}[{index}]"
    parent[place[-1]] = value
    return raw, _key(place)


def _key(place: tuple[Any, ...]) -> str:
    out = ""
    for part in place:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _run_checks(raw: dict[str, Any], tmp_path: Path) -> None:
    """The checks a run makes before its first job: validation, the config it resumes, clip refs, the plan."""
    from omnibench.evaluation.settings import EvaluationSettings
    from omnibench.runner.executors import worker_count
    from omnibench.runner.plan import build_plan, clip_refs

    loaded = validate_mapping(raw, source="c.yaml", base_dir=str(tmp_path))
    resumed = validate_mapping(json.loads(json.dumps(loaded.config.model_dump(mode="json"))), source="c.yaml",
                               base_dir=str(tmp_path))
    assert resumed.hash == loaded.hash
    EvaluationSettings.model_validate(loaded.config.evaluation.model_dump(mode="json"))
    worker_count(loaded.config.executor.workers)
    refs = clip_refs(loaded)
    counts = {}
    for ref, spec in zip(refs, loaded.config.clips, strict=True):
        frames = max(1, round((spec.seconds or 2) * (spec.fps or 10)))
        counts[ref.clip_id] = min(frames, spec.frames) if spec.frames else frames
    build_plan(loaded, refs, counts)


def test_the_walk_sees_the_numbers_of_every_section():
    names = {name for name, _, _ in FIELDS}
    for expected in ("clips[].seed", "clips[].seconds", "evaluation.bootstrap", "evaluation.seed",
                     "executor.workers", "executor.chunk_frames", "sweep.*.points", "sweep.*.seed",
                     "robustness.calibration.seed", "evaluation.distance_bins_m[]", "trackers[].label",
                     "detectors[].label", "clips[].id", "name"):
        assert expected in names, (expected, sorted(names))


def test_every_number_of_the_config_has_both_bounds():
    loose = []
    for name, _, node in FIELDS:
        if node["type"] == "string" or name in UNBOUNDED:
            continue
        low = "minimum" in node or "exclusiveMinimum" in node
        high = "maximum" in node or "exclusiveMaximum" in node
        if not (low and high):
            loose.append(name)
    assert not loose, f"numbers without a lower and an upper bound: {loose}"


def test_every_integer_parameter_of_every_component_has_both_bounds():
    from omnibench import registry

    loose = []
    for reg in (registry.detectors, registry.trackers):
        for info in reg.infos():
            for pname, prop in info.model.model_json_schema().get("properties", {}).items():
                for alt in prop.get("anyOf", [prop]):
                    if alt.get("type") == "integer" and not ({"minimum", "exclusiveMinimum"} & set(alt)
                                                             and {"maximum", "exclusiveMaximum"} & set(alt)):
                        loose.append(f"{info.name}.{pname}")
    assert not loose, f"integer parameters without both bounds: {loose}"


LIMIT_CASES = [(name, place, at, past) for name, place, node in FIELDS if name not in UNBOUNDED
               for at, past in _limits(node)]


@pytest.mark.parametrize(("name", "place", "at", "past"), LIMIT_CASES,
                         ids=[f"{name}={f'{len(at)} chars' if isinstance(at, str) else repr(at)}"
                              for name, _, at, _ in LIMIT_CASES])
def test_validate_and_run_agree_at_and_past_the_limit(name, place, at, past, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    raw, _ = _place_value(place, at)
    _run_checks(raw, tmp_path)  # at the limit: validate and the run's own checks accept it
    raw, key = _place_value(place, past)
    with pytest.raises(OmnibenchError):
        validate_mapping(raw, source="c.yaml", base_dir=str(tmp_path))
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(raw, allow_unicode=True))
    code, _, err = run_cli(["validate", str(tmp_path / "c.yaml")], capsys)
    case = Case(name, lambda t, m: None, [], 2, "c\\.yaml: " + key.replace(".", "\\.").replace("[", "\\[")
                .replace("]", "\\]").replace("*", "\\*") + "$")
    check_outcome(case, code, err)


# --- ids kept exact ------------------------------------------------------------------------------------------


def _evaluate(tmp_path: Path, gt: str, pred: str, capsys) -> dict[str, Any]:
    """CLEAR-MOT of ``omnibench evaluate`` on a MOT ground truth and result file (64x32 images)."""
    folder = Path(tempfile.mkdtemp(dir=tmp_path))
    (folder / "gt.txt").write_text(gt)
    (folder / "pred.txt").write_text(pred)
    code, out, err = run_cli(["evaluate", "--gt", str(folder / "gt.txt"), "--pred", str(folder / "pred.txt"),
                              "--size", "64x32", "-o", str(folder / "m.json")], capsys)
    assert code == 0, err
    doc = json.loads((folder / "m.json").read_text())
    return next(iter(doc["methods"].values()))["tracking"]["clear"]


def test_prediction_ids_differing_above_32_bits_are_two_tracks(tmp_path, capsys):
    gt = "".join(ROW.format(f=f, i=1) + "\n" for f in (1, 2, 3))
    pred = f"1,1,10,10,8,8,1,-1,-1,-1\n2,{2**32 + 1},10,10,8,8,1,-1,-1,-1\n3,{2**32 + 1},10,10,8,8,1,-1,-1,-1\n"
    clear = _evaluate(tmp_path, gt, pred, capsys)
    assert clear["idsw"] == 1 and clear["mota"] == pytest.approx(2 / 3)  # one switch, at frame 2


def test_prediction_ids_equal_in_their_low_32_bits_are_no_duplicates(tmp_path, capsys):
    gt = "1,1,10,10,8,8,1,1,1\n1,2,40,10,8,8,1,1,1\n"
    pred = f"1,1,10,10,8,8,1,-1,-1,-1\n1,{2**32 + 1},40,10,8,8,1,-1,-1,-1\n"  # once refused as "id 1 twice"
    clear = _evaluate(tmp_path, gt, pred, capsys)
    assert clear["matches"] == 2 and clear["idsw"] == 0 and clear["mota"] == 1.0


def test_ids_one_apart_past_2_62_stay_two_tracks(tmp_path, capsys):
    a, b = 2**62, 2**62 + 1
    gt = "".join(f"{f},{a},10,10,8,8,1,1,1\n{f},{b},40,10,8,8,1,1,1\n" for f in (1, 2, 3))
    pred = "".join(f"{f},{a},10,10,8,8,1,-1,-1,-1\n{f},{b},40,10,8,8,1,-1,-1,-1\n" for f in (1, 2, 3))
    clear = _evaluate(tmp_path, gt, pred, capsys)
    assert clear["objects"] == 2 and clear["mt"] == 2 and clear["idsw"] == 0 and clear["mota"] == 1.0
    swapped = "".join(f"{f},{first},10,10,8,8,1,-1,-1,-1\n{f},{second},40,10,8,8,1,-1,-1,-1\n"
                      for f, first, second in ((1, a, b), (2, b, a), (3, b, a)))
    clear = _evaluate(tmp_path, gt, swapped, capsys)
    assert clear["idsw"] == 2  # both tracks swap identities at frame 2


def test_mot_ground_truth_ids_keep_every_bit(tmp_path):
    from omnibench.clips.classes import ClassMap
    from omnibench.clips.formats.mot import MOT_DEFAULT_LABELS, read_mot_ground_truth, read_mot_results

    ids = (2**62, 2**62 + 1, MAX_TRACK_ID)
    (tmp_path / "gt.txt").write_text("".join(f"1,{i},{10 + 10 * k},10,8,8,1,1,1\n" for k, i in enumerate(ids)))
    gt, has_ids, _ = read_mot_ground_truth(tmp_path / "gt.txt", ClassMap(MOT_DEFAULT_LABELS, "t"), 5, None, (64, 32))
    assert has_ids and sorted(o.track_id for o in gt[0]) == list(ids)
    table = read_mot_results(tmp_path / "gt.txt")
    assert table["track_id"].dtype == "int64" and table["track_id"].tolist() == list(ids)


@pytest.mark.parametrize("parquet", [False, True], ids=["json", "parquet"])
def test_native_tables_keep_large_ids_exact(tmp_path, parquet):
    from omnibench.camera.seam import Box
    from omnibench.clips.formats.native import read_native, write_native
    from omnibench.clips.model import ClipInfo, GroundTruthObject
    from tests.clips.clips_factory import write_video

    write_video(tmp_path / "frames.mkv", 3, (64, 32))
    info = ClipInfo("big-ids", 10.0, (64, 32), 3, "perspective", exhaustive=True)
    objs = {f: (GroundTruthObject(2**62, "vehicle", Box(1 + f, 1, 8, 8)),
                GroundTruthObject(2**62 + 1, "vehicle", Box(30 + f, 1, 8, 8)),
                GroundTruthObject(None, "vehicle", Box(50, 1, 8, 8), ignore=True)) for f in range(3)}
    path = write_native(tmp_path / "clip.omnibench.json", info, objs, frames="frames.mkv", parquet=parquet)
    clip = read_native(path)
    assert [sorted((o.track_id is None, o.track_id or 0) for o in clip.ground_truth[f]) for f in range(3)] == \
        [[(False, 2**62), (False, 2**62 + 1), (True, 0)]] * 3


def test_mot_ids_past_64_bits_are_refused_with_file_and_line(tmp_path):
    from omnibench.clips.formats.mot import read_mot_results

    (tmp_path / "pred.txt").write_text(f"1,1,1,1,2,2,1\n2,{2**70},1,1,2,2,1\n")
    with pytest.raises(OmnibenchError) as info:
        read_mot_results(tmp_path / "pred.txt")
    assert info.value.where == f"{tmp_path / 'pred.txt'}:2" and "64-bit" in info.value.what
