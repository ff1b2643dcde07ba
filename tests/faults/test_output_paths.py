"""The output-path rule for every command that writes (omnibench/outputs.py; docs/guarantees.md, Outputs never
replace what is not theirs).

For each writing command of the CLI: its output named as an existing foreign file, as one of its inputs, as a
non-empty foreign folder, and (where the command offers ``--overwrite``) the replacement made with it. Each
refusal is one ``error:`` line naming the path, with nothing written; a replacement changes the output and
nothing else. :func:`test_every_writing_command_is_covered` lists the CLI's commands, so a new command that
writes cannot skip the rule.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import typer

from omnibench.cli import app
from omnibench.errors import OmnibenchError
from omnibench.outputs import OVERWRITE, OutputTarget, claim_output, claim_outputs
from tests.clips.clips_factory import native_clip, write_images, write_video
from tests.faults.cases import CONFIG, both, config, write
from tests.faults.harness import Case, check_no_partial_output, check_outcome, run_cli, snapshot

KEEP = "keep me\n"
#: The rules each writing command is tested against.
RULES = ("foreign file", "input", "foreign folder", "overwrite")


@dataclass(frozen=True)
class OutputCase:
    """A :class:`Case` of one command and one rule.

    Parameters
    ----------
    command : str
        The command path (``clips convert``).
    rule : str
        One of :data:`RULES`.
    case : Case
        What to build and run, and the expected outcome.
    run : bool
        Copy the finished scene run into ``{tmp}/run`` (and its clip into ``{tmp}/clip``) first.
    replaced : str
        For an ``overwrite`` case: the file (relative to ``{tmp}``) that must no longer hold :data:`KEEP`.
    """

    command: str
    rule: str
    case: Case
    run: bool = False
    replaced: str = ""


#: Every command that writes a path the user names, and the option or argument that names it.
WRITES: dict[str, str] = {
    "generate": "--out", "generate-sheet": "--out", "clips convert": "dst", "clips add": "--out",
    "evaluate": "--output", "baseline": "--out", "check": "--out", "compare": "--out", "render": "--out",
    "run": "--run-dir", "sweep": "--run-dir", "export": "--out",
}
#: Writing commands that offer no --overwrite: a run directory is never replaced (finish it with --resume).
NO_OVERWRITE = {"run", "sweep"}
#: Commands that write only their run directory's own files.
OWN_ONLY: dict[str, str] = {"report": "rebuilds report.html, summary.md and figures/ of its run"}
#: Commands that write nothing.
READ_ONLY = {"validate", "list", "generate-summary", "tracker-head-on", "clips inspect"}
#: Options (and argument names) that mean "a path to write": a command with one must be in WRITES.
OUTPUT_OPTS = {"--out", "--output", "-o", "--run-dir", "--strip", "--dst", "dst"}


def foreign(*names: str) -> Callable:
    """A builder writing :data:`KEEP` into each of ``names`` (a foreign file the command must not touch)."""
    return both(*(write(n, KEEP) for n in names))


def _scene(tmp: Path, mp) -> None:
    (tmp / "s.yaml").write_text("base: sunny\n")


def _cvat(tmp: Path, mp) -> None:
    write_video(tmp / "v.avi", 5, (64, 32))
    (tmp / "a.xml").write_text('<?xml version="1.0"?>\n<annotations>\n<version>1.1</version>\n'
                               "<meta><task><size>5</size></task></meta>\n"
                               '<track id="1" label="car">\n<box frame="1" outside="0" xtl="1" ytl="1" xbr="9" ybr="7"/>'
                               "\n</track>\n</annotations>\n")


def _mot(tmp: Path, mp) -> None:
    (tmp / "seq" / "gt").mkdir(parents=True)
    write_video(tmp / "seq" / "video.avi", 5, (64, 32))
    (tmp / "seq" / "gt" / "gt.txt").write_text("1,1,1,2,3,4,1,1,1\n2,1,2,2,3,4,1,1,1\n")
    (tmp / "seq" / "seqinfo.ini").write_text("[Sequence]\nname=s\nframeRate=10\nseqLength=5\nimWidth=64\n"
                                             "imHeight=32\n")


def _images_clip(tmp: Path, mp) -> None:
    native_clip(tmp, num_frames=4, frames="frames")


def _gt_and_pred(tmp: Path, mp) -> None:
    native_clip(tmp, num_frames=6)
    (tmp / "pred.txt").write_text("1,1,2,2,8,8,1,-1,-1,-1\n3,1,2,2,8,8,1,-1,-1,-1\n")


def _baseline(tmp: Path, mp) -> None:
    from omnibench.gate.baseline import Baseline

    Baseline.from_run(tmp / "run").save(tmp / "b.json")


def _second_run(tmp: Path, mp) -> None:
    shutil.copytree(tmp / "run", tmp / "run2")


SWEEP = CONFIG + "sweep:\n  mog2:\n    grid: {var_threshold: [8, 16]}\n"
GEN = ["--seconds", "0.2", "--fps", "5", "--size", "64x32"]
SHEET = ["--preset", "sunny", "--frames", "1", "--seconds", "1", "--size", "64x32"]
CONVERT_NATIVE = ["clips", "convert", "{tmp}/clip.omnibench.json"]
ADD = ["clips", "add", "{tmp}/seq", "--frames", "{tmp}/seq/video.avi"]
EVALUATE = ["evaluate", "--gt", "{tmp}/clip.omnibench.json", "--pred", "{tmp}/pred.txt"]
RENDER = ["render", "{tmp}/run", "--clip", "scene", "--detector", "mog2", "--frames", "2"]
EXISTS = f"already exists (use {OVERWRITE} to replace it)"
NON_EMPTY = f"is a non-empty folder (use {OVERWRITE} to write into it)"
INPUT = "is one of this command's inputs"


def _c(command: str, rule: str, id_: str, build: Callable, argv: list[str], where: str = "", what: str = "",
       code: int = 2, may_create: tuple[str, ...] = (), run: bool = False, replaced: str = "") -> OutputCase:
    return OutputCase(command, rule, Case(f"{command}: {id_}", build, argv, code, where, what,
                                          may_create=("cache*", *may_create)), run=run, replaced=replaced)


CASES: list[OutputCase] = [
    # --- generate: a clip folder ------------------------------------------------------------------------------
    _c("generate", "foreign file", "--out an existing file", foreign("out.txt"),
       ["generate", "sunny", "--out", "{tmp}/out.txt", *GEN], r"out\.txt$", "is a file, not a folder for the clip"),
    _c("generate", "input", "--out the scene file", _scene, ["generate", "{tmp}/s.yaml", "--out", "{tmp}/s.yaml", *GEN,
                                                             "--overwrite"], r"s\.yaml$", INPUT),
    _c("generate", "input", "--out the folder holding the scene file", _scene,
       ["generate", "{tmp}/s.yaml", "--out", "{tmp}", *GEN, "--overwrite"], r"[^/]$", "holds the input"),
    _c("generate", "foreign folder", "--out a folder with a video and labels", foreign("mine/frames.mp4",
                                                                                        "mine/labels/holiday.png"),
       ["generate", "sunny", "--out", "{tmp}/mine", *GEN], r"mine$", NON_EMPTY),
    _c("generate", "overwrite", "--overwrite keeps the files it does not write",
       foreign("mine/notes.txt", "mine/labels/holiday.png", "mine/frames.obf"),
       ["generate", "sunny", "--out", "{tmp}/mine", *GEN, "--overwrite"], code=0,
       may_create=("mine/clip.*", "mine/frames.obf", "mine/labels/000000.png"), replaced="mine/frames.obf"),
    # --- generate-sheet: a PNG file ---------------------------------------------------------------------------
    _c("generate-sheet", "foreign file", "--out an existing file", foreign("s.png"),
       ["generate-sheet", "--out", "{tmp}/s.png", *SHEET], r"s\.png$", EXISTS),
    _c("generate-sheet", "input", "--out the scene file", _scene,
       ["generate-sheet", "--out", "{tmp}/s.yaml", "--preset", "{tmp}/s.yaml", "--overwrite"], r"s\.yaml$", INPUT),
    _c("generate-sheet", "foreign folder", "--out a folder", foreign("mine/x.txt"),
       ["generate-sheet", "--out", "{tmp}/mine", *SHEET, "--overwrite"], r"mine$", "is a folder, not a file"),
    _c("generate-sheet", "overwrite", "--overwrite replaces the file", foreign("s.png"),
       ["generate-sheet", "--out", "{tmp}/s.png", *SHEET, "--overwrite"], code=0, may_create=("s.png",),
       replaced="s.png"),
    # --- clips convert: files, and the folders of MOT, YOLO and VOC -------------------------------------------
    _c("clips convert", "foreign file", "DST an existing file", both(_cvat, foreign("b.xml")),
       ["clips", "convert", "{tmp}/a.xml", "{tmp}/b.xml", "--to", "cvat"], r"b\.xml$", EXISTS),
    _c("clips convert", "foreign file", "MOT into a folder holding a foreign seqinfo.ini",
       both(_images_clip, foreign("seq2/seqinfo.ini")), [*CONVERT_NATIVE, "{tmp}/seq2", "--to", "mot"],
       r"seq2/seqinfo\.ini$", EXISTS),
    _c("clips convert", "input", "DST the CVAT source itself", _cvat,
       ["clips", "convert", "{tmp}/a.xml", "{tmp}/a.xml", "--to", "cvat", "--overwrite"], r"a\.xml$", INPUT),
    _c("clips convert", "input", "a MOT sequence into its own folder", _mot,
       ["clips", "convert", "{tmp}/seq", "{tmp}/seq", "--to", "mot", "--overwrite"], r"seq/gt/gt\.txt$",
       "is part of the input"),
    _c("clips convert", "input", "a MOT gt.txt into its own sequence", _mot,
       ["clips", "convert", "{tmp}/seq/gt/gt.txt", "{tmp}/seq", "--to", "mot", "--overwrite"], r"gt\.txt$", INPUT),
    _c("clips convert", "input", "native onto its own annotation", _images_clip,
       [*CONVERT_NATIVE, "{tmp}", "--to", "native", "--overwrite"], r"clip\.omnibench\.json$", INPUT),
    _c("clips convert", "foreign folder", "YOLO into a folder whose labels/ holds foreign files",
       both(_images_clip, foreign("ds/labels/x.txt")), [*CONVERT_NATIVE, "{tmp}/ds", "--to", "yolo"],
       r"ds/labels$", NON_EMPTY),
    _c("clips convert", "foreign folder", "DST of a file format a non-empty folder",
       both(_cvat, foreign("mine/x.txt")), ["clips", "convert", "{tmp}/a.xml", "{tmp}/mine", "--to", "cvat",
                                              "--overwrite"], r"mine$", "is a folder, not a file"),
    _c("clips convert", "overwrite", "--overwrite replaces the file", both(_cvat, foreign("b.xml")),
       ["clips", "convert", "{tmp}/a.xml", "{tmp}/b.xml", "--to", "cvat", "--overwrite"], code=0,
       may_create=("b.xml",), replaced="b.xml"),
    _c("clips convert", "overwrite", "--overwrite writes YOLO labels beside foreign ones",
       both(_images_clip, foreign("ds/labels/x.txt", "ds/data.yaml")),
       [*CONVERT_NATIVE, "{tmp}/ds", "--to", "yolo", "--overwrite"], code=0,
       may_create=("ds/labels/0*", "ds/data.yaml"), replaced="ds/data.yaml"),
    # --- clips add: a manifest file ---------------------------------------------------------------------------
    _c("clips add", "foreign file", "--out an existing file", both(_mot, foreign("m.yaml")),
       [*ADD, "--out", "{tmp}/m.yaml"], r"m\.yaml$", EXISTS),
    _c("clips add", "input", "--out the annotation file", _mot,
       ["clips", "add", "{tmp}/seq/gt/gt.txt", "--frames", "{tmp}/seq/video.avi", "--out", "{tmp}/seq/gt/gt.txt",
        "--overwrite"], r"gt\.txt$", INPUT),
    _c("clips add", "input", "--out a file of the sequence folder", _mot,
       [*ADD, "--out", "{tmp}/seq/seqinfo.ini", "--overwrite"], r"seqinfo\.ini$", "is part of the input"),
    _c("clips add", "foreign folder", "--out a folder", both(_mot, foreign("mine/x.txt")),
       [*ADD, "--out", "{tmp}/mine", "--overwrite"], r"mine$", "is a folder, not a file for the manifest"),
    _c("clips add", "overwrite", "--overwrite replaces the file", both(_mot, foreign("m.yaml")),
       [*ADD, "--out", "{tmp}/m.yaml", "--overwrite"], code=0, may_create=("m.yaml",), replaced="m.yaml"),
    # --- evaluate -o: a metrics file --------------------------------------------------------------------------
    _c("evaluate", "foreign file", "-o an existing file", both(_gt_and_pred, foreign("m.json")),
       [*EVALUATE, "-o", "{tmp}/m.json"], r"m\.json$", EXISTS),
    _c("evaluate", "input", "-o the result file", _gt_and_pred, [*EVALUATE, "-o", "{tmp}/pred.txt", "--overwrite"],
       r"pred\.txt$", INPUT),
    _c("evaluate", "input", "-o the clip's video", _gt_and_pred, [*EVALUATE, "-o", "{tmp}/frames.mkv", "--overwrite"],
       r"frames\.mkv$", INPUT),
    _c("evaluate", "foreign folder", "-o a non-empty folder", both(_gt_and_pred, foreign("mine/x.txt")),
       [*EVALUATE, "-o", "{tmp}/mine", "--overwrite"], r"mine$", "is a folder, not a file for the metrics"),
    _c("evaluate", "foreign folder", "-o an empty folder", both(_gt_and_pred, lambda t, m: (t / "empty").mkdir()),
       [*EVALUATE, "-o", "{tmp}/empty"], r"empty$", "is a folder, not a file"),
    _c("evaluate", "overwrite", "--overwrite replaces the file", both(_gt_and_pred, foreign("m.json")),
       [*EVALUATE, "-o", "{tmp}/m.json", "--overwrite"], code=0, may_create=("m.json",), replaced="m.json"),
    # --- baseline --out: a baseline file ----------------------------------------------------------------------
    _c("baseline", "foreign file", "--out the config", foreign("c.yaml"),
       ["baseline", "{tmp}/run", "--out", "{tmp}/c.yaml"], r"c\.yaml$", EXISTS, run=True),
    _c("baseline", "input", "--out a file of the run", lambda t, m: None,
       ["baseline", "{tmp}/run", "--out", "{tmp}/run/metrics.json", "--overwrite"], r"metrics\.json$",
       "is part of the input", run=True),
    _c("baseline", "input", "--out the run directory", lambda t, m: None,
       ["baseline", "{tmp}/run", "--out", "{tmp}/run", "--overwrite"], r"run$", INPUT, run=True),
    _c("baseline", "foreign folder", "--out a folder", foreign("mine/x.txt"),
       ["baseline", "{tmp}/run", "--out", "{tmp}/mine"], r"mine$", "is a folder, not a file for the baseline",
       run=True),
    _c("baseline", "overwrite", "--overwrite replaces the file", foreign("c.yaml"),
       ["baseline", "{tmp}/run", "--out", "{tmp}/c.yaml", "--overwrite"], code=0, may_create=("c.yaml",),
       run=True, replaced="c.yaml"),
    # --- check --out: a Markdown file and its JSON beside it --------------------------------------------------
    _c("check", "foreign file", "--out beside an existing JSON file", both(_baseline, foreign("g.json")),
       ["check", "{tmp}/run", "--baseline", "{tmp}/b.json", "--out", "{tmp}/g.md"], r"g\.json$", EXISTS, run=True),
    _c("check", "input", "--out the baseline", _baseline,
       ["check", "{tmp}/run", "--baseline", "{tmp}/b.json", "--out", "{tmp}/b.json", "--overwrite"], r"b\.json$",
       INPUT, run=True),
    _c("check", "input", "--out beside a file of the run", _baseline,
       ["check", "{tmp}/run", "--baseline", "{tmp}/b.json", "--out", "{tmp}/run/metrics.md", "--overwrite"],
       r"run/metrics\.json$", "is part of the input", run=True),
    _c("check", "foreign folder", "--out a folder", both(_baseline, foreign("mine/x.txt")),
       ["check", "{tmp}/run", "--baseline", "{tmp}/b.json", "--out", "{tmp}/mine"], r"mine$", "is a folder",
       run=True),
    _c("check", "overwrite", "--overwrite replaces both files", both(_baseline, foreign("g.md", "g.json")),
       ["check", "{tmp}/run", "--baseline", "{tmp}/b.json", "--out", "{tmp}/g.md", "--overwrite"], code=0,
       may_create=("g.md", "g.json"), run=True, replaced="g.json"),
    _c("check", "overwrite", "the run's own gate files are replaced without it", both(_baseline, foreign(
        "run/gate.md")), ["check", "{tmp}/run", "--baseline", "{tmp}/b.json"], code=0,
       may_create=("run/gate.md", "run/gate.json"), run=True, replaced="run/gate.md"),
    # --- compare --out: an HTML or Markdown file --------------------------------------------------------------
    _c("compare", "foreign file", "--out an existing file", both(_second_run, foreign("c.html")),
       ["compare", "{tmp}/run", "{tmp}/run2", "--out", "{tmp}/c.html"], r"c\.html$", EXISTS, run=True),
    _c("compare", "foreign file", "the default compare.html exists", both(_second_run, foreign("compare.html")),
       ["compare", "{tmp}/run", "{tmp}/run2"], r"compare\.html$", EXISTS, run=True),
    _c("compare", "input", "--out a file of a run", _second_run,
       ["compare", "{tmp}/run", "{tmp}/run2", "--out", "{tmp}/run2/manifest.json", "--overwrite", "--format", "md"],
       r"manifest\.json$", "is part of the input", run=True),
    _c("compare", "foreign folder", "--out a folder", both(_second_run, foreign("mine/x.txt")),
       ["compare", "{tmp}/run", "{tmp}/run2", "--out", "{tmp}/mine"], r"mine$", "is a folder", run=True),
    _c("compare", "overwrite", "--overwrite replaces the file", both(_second_run, foreign("c.md")),
       ["compare", "{tmp}/run", "{tmp}/run2", "--out", "{tmp}/c.md", "--format", "md", "--overwrite"], code=0,
       may_create=("c.md",), run=True, replaced="c.md"),
    # --- export --out: a folder of the reference tools' layout ------------------------------------------------
    _c("export", "foreign file", "--out an existing file", foreign("out.txt"),
       ["export", "{tmp}/run", "--to", "mot", "--out", "{tmp}/out.txt"], r"out\.txt$",
       "is a file, not a folder for the export", run=True),
    _c("export", "input", "--out the run directory", lambda tmp, mp: None,
       ["export", "{tmp}/run", "--to", "mot", "--out", "{tmp}/run", "--overwrite"], r"run$", INPUT, run=True),
    _c("export", "foreign folder", "--out a non-empty folder", foreign("mine/x.txt"),
       ["export", "{tmp}/run", "--to", "mot", "--out", "{tmp}/mine"], r"mine$", NON_EMPTY, run=True),
    _c("export", "overwrite", "--overwrite writes into the folder and keeps the files it does not write",
       foreign("mine/notes.txt"), ["export", "{tmp}/run", "--to", "mot", "--out", "{tmp}/mine", "--overwrite"],
       code=0, may_create=("mine/*",), run=True),
    # --- render --out / --strip: a video and a PNG ------------------------------------------------------------
    _c("render", "foreign file", "--out an existing file", foreign("o.mp4"), [*RENDER, "--out", "{tmp}/o.mp4"],
       r"o\.mp4$", EXISTS, run=True),
    _c("render", "foreign file", "--strip an existing file", foreign("s.png"),
       [*RENDER, "--out", "{tmp}/o.mp4", "--strip", "{tmp}/s.png"], r"s\.png$", EXISTS, run=True),
    _c("render", "input", "--out a frame of the clip", lambda t, m: None,
       [*RENDER, "--clip-path", "{tmp}/clip/clip.omnibench.json", "--out", "{tmp}/clip/frames/000001.png",
        "--overwrite"], r"000001\.png$", INPUT, run=True),
    _c("render", "input", "--strip a file of the run", lambda t, m: None,
       [*RENDER, "--out", "{tmp}/o.mp4", "--strip", "{tmp}/run/jobs.json", "--overwrite"], r"jobs\.json$",
       "is part of the input", run=True),
    _c("render", "input", "--out and --strip the same file", lambda t, m: None,
       [*RENDER, "--out", "{tmp}/o.mp4", "--strip", "{tmp}/o.mp4"], r"o\.mp4$", "is named twice", run=True),
    _c("render", "foreign folder", "--out a folder", foreign("mine/x.txt"), [*RENDER, "--out", "{tmp}/mine"],
       r"mine$", "is a folder", run=True),
    _c("render", "overwrite", "--overwrite replaces the file", foreign("o.mp4"),
       [*RENDER, "--out", "{tmp}/o.mp4", "--overwrite"], code=0, may_create=("o.mp4",), run=True,
       replaced="o.mp4"),
    # --- run / sweep --run-dir: a new run directory -----------------------------------------------------------
    *(_c(cmd, "foreign file", "--run-dir an existing file", both(build, foreign("out.txt")),
         [cmd, "{tmp}/c.yaml", "--run-dir", "{tmp}/out.txt"], r"out\.txt$", "is a file, not a folder")
      for cmd, build in (("run", config()), ("sweep", write("c.yaml", SWEEP)))),
    *(_c(cmd, "input", "--run-dir the config", build, [cmd, "{tmp}/c.yaml", "--run-dir", "{tmp}/c.yaml"],
         r"c\.yaml$", INPUT) for cmd, build in (("run", config()), ("sweep", write("c.yaml", SWEEP)))),
    *(_c(cmd, "input", "--run-dir the folder holding the config", build,
         [cmd, "{tmp}/c.yaml", "--run-dir", "{tmp}"], r"[^/]$", "holds the input")
      for cmd, build in (("run", config()), ("sweep", write("c.yaml", SWEEP)))),
    *(_c(cmd, "foreign folder", "--run-dir a non-empty folder", both(build, foreign("mine/x.txt")),
         [cmd, "{tmp}/c.yaml", "--run-dir", "{tmp}/mine"], r"mine$", "non-empty folder that is not a run directory")
      for cmd, build in (("run", config()), ("sweep", write("c.yaml", SWEEP)))),
]


@pytest.fixture(scope="module")
def scene(scene_run: Path) -> tuple[Path, Path]:
    """The finished scene run and its clip folder."""
    return scene_run, scene_run.parent.parent / "clip"


@pytest.mark.parametrize("item", CASES, ids=[c.case.id for c in CASES])
def test_output_rule(item: OutputCase, request, tmp_path, monkeypatch, capsys):
    case = item.case
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    monkeypatch.chdir(tmp_path)
    if item.run:
        run, clip = request.getfixturevalue("scene")
        shutil.copytree(run, tmp_path / "run")
        shutil.copytree(clip, tmp_path / "clip")
    case.build(tmp_path, monkeypatch)
    before = snapshot(tmp_path)
    code, _, err = run_cli([a.replace("{tmp}", str(tmp_path)) for a in case.argv], capsys)
    check_outcome(case, code, err)
    assert code == case.code, err
    after = snapshot(tmp_path)
    check_no_partial_output(case, before, after)
    if item.replaced:
        assert (tmp_path / item.replaced).read_bytes() != KEEP.encode(), f"{item.replaced} was not replaced"


def test_case_ids_are_unique():
    assert len({c.case.id for c in CASES}) == len(CASES)


def _commands(group: Any, prefix: str = "") -> dict[str, Any]:
    """Every command below ``group`` (typer's click group), by its path (``clips convert``)."""
    out: dict[str, Any] = {}
    for name, command in group.commands.items():
        path = f"{prefix}{name}"
        if hasattr(command, "commands"):
            out.update(_commands(command, path + " "))
        else:
            out[path] = command
    return out


COMMANDS = _commands(typer.main.get_command(app))


def test_every_writing_command_is_covered():
    """Every command of the CLI is declared writing, own-only or read-only; every writing command has a case of
    each rule (``overwrite`` only where it offers the option), and only writing commands take an output path."""
    declared = set(WRITES) | set(OWN_ONLY) | READ_ONLY
    assert set(COMMANDS) == declared, f"undeclared: {sorted(set(COMMANDS) - declared)}, gone: " \
                                      f"{sorted(declared - set(COMMANDS))}"
    for path, command in COMMANDS.items():
        names = {p.name for p in command.params}
        writes = {o for p in command.params for o in p.opts} & OUTPUT_OPTS
        if path not in WRITES:
            assert not writes, f"{path} takes an output path ({sorted(writes)}): add it to WRITES"
            continue
        assert WRITES[path] in writes, f"{path}: no {WRITES[path]}"
        offers = "overwrite" in names
        assert offers == (path not in NO_OVERWRITE), f"{path}: {OVERWRITE} offered: {offers}"
        if offers:
            option = next(p for p in command.params if p.name == "overwrite")
            assert option.opts == [OVERWRITE] and option.help and "never one of the command's inputs" in option.help
        rules = {c.rule for c in CASES if c.command == path}
        expected = set(RULES) - ({"overwrite"} if path in NO_OVERWRITE else set())
        assert rules >= expected, f"{path}: no case for {sorted(expected - rules)}"
        assert OVERWRITE in (command.help or "") or path in NO_OVERWRITE, f"{path}: its help does not say the rule"


# --- the helper itself ---------------------------------------------------------------------------------------


def test_a_new_path_and_an_empty_folder_are_claimed(tmp_path):
    assert claim_output(tmp_path / "a" / "b.json", "the result") == tmp_path / "a" / "b.json"
    (tmp_path / "empty").mkdir()
    assert claim_output(tmp_path / "empty", "the clip", kind="folder") == tmp_path / "empty"
    assert not (tmp_path / "a").exists()


def test_symbolic_links_and_dot_dot_are_resolved(tmp_path):
    (tmp_path / "in").mkdir()
    source = tmp_path / "in" / "a.xml"
    source.write_text(KEEP)
    (tmp_path / "link.xml").symlink_to(source)
    (tmp_path / "dir").symlink_to(tmp_path / "in", target_is_directory=True)
    for alias in (tmp_path / "link.xml", tmp_path / "dir" / "a.xml", tmp_path / "in" / ".." / "in" / "a.xml"):
        with pytest.raises(OmnibenchError, match="is one of this command's inputs"):
            claim_output(alias, "the annotation", inputs=[source], overwrite=True)
    os.link(source, tmp_path / "hard.xml")
    with pytest.raises(OmnibenchError, match="is one of this command's inputs"):
        claim_output(tmp_path / "hard.xml", "the annotation", inputs=[source], overwrite=True)
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    with pytest.raises(OmnibenchError, match="already exists"):
        claim_output(tmp_path / "dangling", "the result")


def test_a_folder_holding_an_input_and_a_file_in_an_input_folder_are_refused(tmp_path):
    write_images(tmp_path / "frames", 2, (8, 8))
    with pytest.raises(OmnibenchError, match="holds the input"):
        claim_output(tmp_path, "the clip", kind="folder", inputs=[tmp_path / "frames" / "000000.png"], overwrite=True)
    with pytest.raises(OmnibenchError, match="is part of the input"):
        claim_output(tmp_path / "frames" / "000001.png", "the strip", inputs=[tmp_path / "frames"], overwrite=True)
    # a new file inside an input folder overwrites nothing
    assert claim_output(tmp_path / "frames" / "new.json", "the result", inputs=[tmp_path / "frames"])


def test_below_a_file_named_twice_and_no_option(tmp_path):
    (tmp_path / "f.txt").write_text(KEEP)
    with pytest.raises(OmnibenchError, match="cannot be created: .*f.txt is not a folder"):
        claim_output(tmp_path / "f.txt" / "x" / "y.json", "the result", overwrite=True)
    with pytest.raises(OmnibenchError, match="is named twice, for the video and for the strip"):
        claim_outputs([OutputTarget(tmp_path / "o.mp4", "the video"),
                       OutputTarget(tmp_path / "." / "o.mp4", "the strip")])
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "x").write_text(KEEP)
    with pytest.raises(OmnibenchError) as exc:
        claim_output(tmp_path / "mine", "a run directory", kind="folder", overwrite=True, option=None,
                     hint="choose an empty or new --run-dir")
    assert exc.value.what == "is a non-empty folder that is not a run directory (choose an empty or new --run-dir)"


def test_the_error_is_one_line_naming_the_path(tmp_path):
    (tmp_path / "b.json").write_text(KEEP)
    with pytest.raises(OmnibenchError) as exc:
        claim_output(tmp_path / "b.json", "the baseline")
    assert exc.value.one_line() == f"error: {tmp_path / 'b.json'}: already exists (use --overwrite to replace it)"


def test_the_overwrite_help_names_what_it_replaces():
    for path in set(WRITES) - NO_OVERWRITE:
        option = next(p for p in COMMANDS[path].params if p.name == "overwrite")
        assert option.help.startswith("Replace "), (path, option.help)
