"""Containment (docs/guarantees.md, "Containment"): nothing is read outside where it belongs without the user's say,
no value taken from the environment is recorded, and every suggested command line is shell-quoted.

* Run-directory files: a ``jobs.json`` job id with ``..`` or a ``/``, a job folder that is a link out of ``jobs/``,
  a ``readings.json`` path out of the run directory: ``render`` and ``report`` refuse them in one line.
* Clip files: a COCO ``file_name``, a clip manifest's ``path`` or ``annotation``, and the frame paths that the native,
  MOT, CVAT, YOLO, VOC and DETRAC files name, outside the dataset folder, the manifest's folder and the data root,
  are refused in one line, and read (with a warning ``clips inspect`` prints) when the user allows it.
* ``${OB_SECRET}`` in a config: its value is in no file of the run directory (every byte searched), the run
  resumes and its report rebuilds with the variables taken from the environment again.
* The report's suggested ``omnibench render`` command, for a clip id ``x; touch PWNED #``, splits back into the id.
"""

from __future__ import annotations

import html
import json
import re
import shlex
import shutil
import textwrap
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from omnibench.clips.convert import convert_clip
from omnibench.clips.formats.native import read_native
from omnibench.rundir import job_problem, seal_job
from tests.clips.clips_factory import native_clip
from tests.clips.test_clips_detrac import detrac_sequence
from tests.faults.harness import Case, check_no_partial_output, check_outcome, run_cli, snapshot

#: The value of ``OB_SECRET`` (also part of the clip folder's name, given by ``OB_ROOT``).
SECRET = "s3cr3t-b7e1f04a"
#: A clip id that is a shell command when pasted unquoted.
HOSTILE = "x; touch PWNED #"

CONFIG = textwrap.dedent("""\
    name: contain
    description: "token ${OB_SECRET} of the team"
    clips:
      - id: "x; touch PWNED #"
        path: ${OB_ROOT}/clip.omnibench.json
    detectors:
      - name: mog2
        params: {processing_width: 160}
    trackers:
      - name: paper_kalman
    evaluation:
      bootstrap: 20
      warmup_frames: 2
    report:
      formats: [html, md]
    """)


@pytest.fixture(scope="module")
def made(tmp_path_factory) -> dict[str, Any]:
    """A finished run of :data:`CONFIG` (its clip under a folder named with the secret), never modified by tests."""
    root = tmp_path_factory.mktemp("contain")
    clip_root = root / f"data-{SECRET}" / "clip"
    native_clip(clip_root, num_frames=12, size=(160, 80), projection="perspective")
    (root / "c.yaml").write_text(CONFIG)
    env = {"OMNIBENCH_CACHE": str(root / "cache"), "OB_SECRET": SECRET, "OB_ROOT": str(clip_root)}
    with pytest.MonkeyPatch.context() as mp:
        for k, v in env.items():
            mp.setenv(k, v)
        from omnibench.cli import main
        try:
            main(["run", str(root / "c.yaml"), "--run-dir", str(root / "run"), "--workers", "1", "--quiet"])
        except SystemExit as exc:
            assert not exc.code, exc.code
    return {"root": root, "run": root / "run", "env": env}


@pytest.fixture
def env(made, monkeypatch):
    """The run's environment (cache, ``OB_SECRET``, ``OB_ROOT``) for one test."""
    for k, v in made["env"].items():
        monkeypatch.setenv(k, v)
    return made["env"]


def _secret_files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file()
                  and SECRET.encode() in p.read_bytes())


# --- environment values are recorded by name ---------------------------------------------------------------------

def test_no_resolved_environment_value_in_any_run_file(made):
    run = made["run"]
    names = {p.name for p in run.iterdir()}
    assert {"manifest.json", "jobs.json", "metrics.json", "report.html", "summary.md"} <= names
    assert _secret_files(run) == []
    manifest = json.loads((run / "manifest.json").read_text())
    assert manifest["config"]["description"] == "token ${OB_SECRET} of the team"
    assert manifest["config"]["clips"][0]["path"] == "${OB_ROOT}/clip.omnibench.json"
    jobs = json.loads((run / "jobs.json").read_text())
    assert [c["path"] for c in jobs["clips"]] == ["${OB_ROOT}/clip.omnibench.json"]
    assert "token ${OB_SECRET} of the team" in html.unescape((run / "report.html").read_text())


@pytest.mark.slow  # about 10 s: the resume re-combines every reading
def test_resume_and_report_take_the_variables_again(made, env, tmp_path, capsys):
    run = tmp_path / "run"
    shutil.copytree(made["run"], run)
    code, out, err = run_cli(["run", "--resume", str(run), "--workers", "1", "--quiet"], capsys)
    assert code == 0, err
    code, _, err = run_cli(["report", str(run)], capsys)
    assert code == 0, err
    assert "overlay strip not drawn" not in (run / "summary.md").read_text()  # the clip reopened from ${OB_ROOT}
    assert _secret_files(run) == []
    assert json.loads((run / "metrics.json").read_text()) == json.loads((made["run"] / "metrics.json").read_text())


def test_resume_without_the_variable_names_it(made, env, tmp_path, capsys, monkeypatch):
    run = tmp_path / "run"
    shutil.copytree(made["run"], run)
    monkeypatch.delenv("OB_ROOT")
    before = snapshot(tmp_path)
    code, _, err = run_cli(["run", "--resume", str(run), "--workers", "1", "--quiet"], capsys)
    check_outcome(Case("resume", lambda t, m: None, [], 2, r"manifest\.json: config\.clips\[0\]\.path$",
                       "environment variable OB_ROOT is not set"), code, err)
    check_no_partial_output(Case("resume", lambda t, m: None, []), before, snapshot(tmp_path))


def test_a_derived_config_records_the_variables_by_name_too(tmp_path, monkeypatch):
    from omnibench.config import load_config
    from omnibench.runner.reading_configs import raw_config, sub_config

    monkeypatch.setenv("OB_SECRET", SECRET)
    (tmp_path / "c.yaml").write_text("description: ${OB_SECRET}\nclips: [{synthetic: sunny, seconds: 1}]\n"
                                     "detectors: [{name: mog2, label: m}]\nevaluation:\n  bootstrap: ${OB_N:-30}\n")
    loaded = load_config(tmp_path / "c.yaml")
    assert loaded.config.description == SECRET and loaded.config.evaluation.bootstrap == 30
    assert loaded.record()["description"] == "${OB_SECRET}"
    assert loaded.record()["evaluation"]["bootstrap"] == "${OB_N:-30}"
    raw = raw_config(loaded)
    raw["evaluation"]["bootstrap"] = 40  # a reading changing a value records the new value
    sub = sub_config(loaded, raw, "x")
    assert sub.record()["description"] == "${OB_SECRET}" and sub.record()["evaluation"]["bootstrap"] == 40


# --- suggested commands are shell-quoted -----------------------------------------------------------------------------

def test_the_suggested_render_command_quotes_a_hostile_clip_id(made):
    text = html.unescape((made["run"] / "report.html").read_text())
    match = re.search(r"Write the full video with: (omnibench render [^<\n]*overlay\.webm)", text)
    assert match, "no suggested render command in the report"
    words = shlex.split(match.group(1))
    assert words[words.index("--clip") + 1] == HOSTILE
    assert words[:3] == ["omnibench", "render", "RUN_DIR"] and words[-2:] == ["--out", "overlay.webm"]


# --- paths read from run-directory files stay in the run directory -----------------------------------------------------

def _forged(edit: Callable[[Path], None], made: dict[str, Any]) -> Callable:
    """A copy of the finished run as ``tmp/run``, a copy of its jobs beside it in ``tmp/elsewhere``, then ``edit``."""
    def build(tmp: Path, mp) -> None:
        shutil.copytree(made["run"], tmp / "run")
        shutil.copytree(made["run"] / "jobs", tmp / "elsewhere")
        edit(tmp)
    return build


def _jobs(tmp: Path, change: Callable[[dict], None]) -> None:
    path = tmp / "run" / "jobs.json"
    doc = json.loads(path.read_text())
    change(doc)
    path.write_text(json.dumps(doc))


def _job_id(index: int | None, job_id: str) -> Callable[[Path], None]:
    """Evaluate job 0's id (``index`` None) or its detect job ``index`` set to ``job_id``; the job it replaces copied
    to where ``job_id`` leads, so that following the forgery would read a whole job."""
    def edit(tmp: Path) -> None:
        entry = json.loads((tmp / "run" / "jobs.json").read_text())["evaluate"][0]
        old = entry["job_id"] if index is None else entry["detect_jobs"][index]
        target = (tmp / "run" / "jobs" / job_id) if not job_id.startswith("/") else None
        if target is not None:
            shutil.copytree(tmp / "run" / "jobs" / old, target.resolve(), dirs_exist_ok=True)

        def change(doc: dict) -> None:
            if index is None:
                doc["evaluate"][0]["job_id"] = job_id
            else:
                doc["evaluate"][0]["detect_jobs"][index] = job_id
        _jobs(tmp, change)
    return edit


def _linked_detect_job(tmp: Path) -> None:
    """The detect job's folder replaced by a link to its copy outside the run directory."""
    job = json.loads((tmp / "run" / "jobs.json").read_text())["evaluate"][0]["detect_jobs"][0]
    shutil.rmtree(tmp / "run" / "jobs" / job)
    (tmp / "run" / "jobs" / job).symlink_to(tmp / "elsewhere" / job, target_is_directory=True)


def _readings_path(tmp: Path) -> None:
    path = tmp / "run" / "readings.json"
    doc = json.loads(path.read_text())
    doc["readings"][-1]["metrics"] = "../elsewhere/metrics.json"
    path.write_text(json.dumps(doc))


RENDER = ["render", "{tmp}/run", "--clip", HOSTILE, "--detector", "mog2", "--tracker", "paper_kalman",
          "--out", "{tmp}/o.mp4"]
JOBS = r"run/jobs\.json$"


def _run_dir_cases(made) -> list[Case]:
    return [
        Case("render: an evaluate job id with ..", _forged(_job_id(None, "../../elsewhere/eval"), made), RENDER, 2,
             JOBS, "is not a plain folder name"),
        Case("report: an evaluate job id with ..", _forged(_job_id(None, "../../elsewhere/eval"), made),
             ["report", "{tmp}/run"], 2, JOBS, "is not a plain folder name"),
        Case("render: a detect job id with ..", _forged(_job_id(0, "../../elsewhere/det"), made), RENDER, 2, JOBS,
             "leads outside the run directory"),
        Case("render: an absolute detect job id", _forged(_job_id(0, "/etc"), made), RENDER, 2, JOBS,
             "is not a plain folder name"),
        Case("render: a detect job folder linked out of jobs/", _forged(_linked_detect_job, made), RENDER, 2, JOBS,
             "is not a folder of the run's jobs/"),
    ]


CASE_IDS = ["render: an evaluate job id with ..", "report: an evaluate job id with ..",
            "render: a detect job id with ..", "render: an absolute detect job id",
            "render: a detect job folder linked out of jobs/"]


def _check(case: Case, tmp_path: Path, monkeypatch, capsys) -> str:
    case.build(tmp_path, monkeypatch)
    before = snapshot(tmp_path)
    code, _, err = run_cli([a.replace("{tmp}", str(tmp_path)) for a in case.argv], capsys)
    check_outcome(case, code, err)
    check_no_partial_output(case, before, snapshot(tmp_path))
    return err


@pytest.mark.parametrize("index", range(len(CASE_IDS)), ids=CASE_IDS)
def test_run_directory_paths_stay_inside(made, env, index, tmp_path, monkeypatch, capsys):
    case = _run_dir_cases(made)[index]
    assert case.id == CASE_IDS[index]
    monkeypatch.chdir(tmp_path)
    _check(case, tmp_path, monkeypatch, capsys)


def test_the_forged_render_reads_fine_without_the_forgery(made, env, tmp_path, capsys):
    """The cases above fail for their forgery only: the copied run renders."""
    shutil.copytree(made["run"], tmp_path / "run")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in RENDER]
    code, _, err = run_cli(argv, capsys)
    assert code == 0, err
    assert (tmp_path / "o.mp4").stat().st_size > 0


def test_a_readings_path_out_of_the_run_is_refused(made, tmp_path):
    from omnibench.errors import OmnibenchError
    from omnibench.rundir import RunDirectory

    _forged(_readings_path, made)(tmp_path, None)
    with pytest.raises(OmnibenchError) as caught:
        _ = RunDirectory(tmp_path / "run").readings
    assert caught.value.where.endswith("readings.json") and "not a path inside the run directory" in caught.value.what


def test_a_job_record_naming_a_file_outside_its_folder_is_not_trusted(tmp_path):
    folder = tmp_path / "job"
    folder.mkdir()
    (folder / "a.txt").write_text("a")
    (tmp_path / "secret.txt").write_text("s")
    seal_job(folder, {"kind": "detect"})
    record = json.loads((folder / "job.json").read_text())
    record["files"]["../secret.txt"] = record["files"].pop("a.txt")
    (folder / "job.json").write_text(json.dumps(record))
    assert "names a file outside its folder" in (job_problem(folder) or "")


# --- paths in manifests and annotations stay in the data root or the manifest's folder --------------------------------

def _coco(name_of: Callable[[int], str]) -> Callable:
    """``tmp/ds/coco.json`` whose image ``file_name`` values are ``name_of(i)``; the images are in ``tmp/outside``."""
    def build(tmp: Path, mp) -> None:
        from tests.clips.clips_factory import write_images

        write_images(tmp / "outside", 3, (64, 48))
        (tmp / "ds").mkdir()
        doc = {"images": [{"id": i + 1, "file_name": name_of(i), "width": 64, "height": 48, "frame_id": i}
                          for i in range(3)],
               "annotations": [{"id": 1, "image_id": 1, "category_id": 1, "bbox": [2, 2, 10, 10]}],
               "categories": [{"id": 1, "name": "car"}]}
        (tmp / "ds" / "coco.json").write_text(json.dumps(doc))
    return build


def _manifest(extra: str = "", annotation: str = "../../elsewhere/gt.txt", path: str = "seq") -> Callable:
    """``tmp/ann/m.yaml``: frames in ``tmp/ann/seq/img1``, the MOT ground truth in ``tmp/elsewhere/gt.txt``."""
    def build(tmp: Path, mp) -> None:
        from tests.clips.clips_factory import write_images

        write_images(tmp / "ann" / "seq" / "img1", 3, (64, 48), pattern="%06d.jpg", first=1)
        (tmp / "elsewhere").mkdir()
        (tmp / "elsewhere" / "gt.txt").write_text("1,1,2,2,10,10,1,1,1\n")
        shutil.copytree(tmp / "ann" / "seq", tmp / "elsewhere" / "seq")
        (tmp / "ann" / "m.yaml").write_text(
            f"id: m\ndata_source: a test\nformat: mot\npath: {path}\nannotation: {annotation}\nframes: img1\n"
            f"fps: 10\nprojection: perspective\nexhaustive: true\n{extra}")
    return build


def _converted(to: str, dst: str) -> Callable:
    """A native clip with an image folder in ``tmp/src``, converted to ``to`` at ``tmp/out/<dst>`` (it names the frames
    of ``tmp/src``, outside its own folder)."""
    def build(tmp: Path, mp) -> None:
        clip = read_native(native_clip(tmp / "src", num_frames=4, projection="perspective", frames="frames"))
        convert_clip(clip, tmp / "out" / dst, to)
    return build


def _detrac(tmp: Path, mp) -> None:
    """A DETRAC XML in ``tmp/ds`` whose sequence name climbs to the images in ``tmp/elsewhere``."""
    xml = detrac_sequence(tmp / "elsewhere")
    (tmp / "ds").mkdir()
    (tmp / "ds" / "seq.xml").write_text(xml.read_text().replace('name="MVI_00001"', 'name="../elsewhere/MVI_00001"'))
    xml.unlink()


def _yolo(tmp: Path, mp) -> None:
    """A YOLO folder ``tmp/ds`` whose ``data.yaml`` ``path`` climbs to the images of ``tmp/elsewhere``."""
    from tests.clips.test_clips_yolo_voc import yolo_folder

    yolo_folder(tmp / "elsewhere")
    (tmp / "ds").mkdir()
    shutil.move(tmp / "elsewhere" / "labels", tmp / "ds" / "labels")
    (tmp / "ds" / "data.yaml").write_text("path: ../elsewhere\ntrain: images\nnames: {0: car, 1: person, 2: bicycle}\n")


def inspect(target: str, *flags: str) -> list[str]:
    return ["clips", "inspect", "{tmp}/" + target, *flags]


OUTSIDE = "lies outside"
CLIP_CASES = [
    Case("COCO file_name with ..", _coco(lambda i: f"../outside/{i:06d}.png"), inspect("ds/coco.json"), 2,
         r"coco\.json: image 1 file_name$", OUTSIDE),
    Case("COCO absolute file_name", _coco(lambda i: f"/{i:06d}.png"), inspect("ds/coco.json"), 2,
         r"coco\.json: image 1 file_name$", OUTSIDE),
    Case("manifest annotation with ..", _manifest(), inspect("ann/m.yaml"), 2, r"m\.yaml: annotation$",
         "outside the manifest's folder"),
    Case("manifest path with ..", _manifest(path="../elsewhere/seq", annotation="../gt.txt"), inspect("ann/m.yaml"),
         2, r"m\.yaml: path$", "set allow_outside: true in the manifest"),
    Case("native frames with ..", _converted("native", "n"), inspect("out/n/clip.omnibench.json"), 2,
         r"clip\.omnibench\.json: frames$", OUTSIDE),
    Case("MOT seqinfo frames with ..", _converted("mot", "mot"), inspect("out/mot"), 2,
         r"seqinfo\.ini: omnibench\.frames$", OUTSIDE),
    Case("CVAT meta frames with ..", _converted("cvat", "a.xml"), inspect("out/a.xml"), 2,
         r"a\.xml: meta\.omnibench\.frames$", OUTSIDE),
    Case("COCO written elsewhere", _converted("coco", "c.json"), inspect("out/c.json"), 2,
         r"c\.json: image 1 file_name$", OUTSIDE),
    Case("YOLO train with ..", _converted("yolo", "y"), inspect("out/y"), 2, r"data\.yaml: path and train$", OUTSIDE),
    Case("YOLO data.yaml path with ..", _yolo, inspect("ds"), 2, r"data\.yaml: path and train$", OUTSIDE),
    Case("VOC path with ..", _converted("voc", "v"), inspect("out/v"), 2, r"000000\.xml: path$", OUTSIDE),
    Case("DETRAC sequence name with ..", _detrac, inspect("ds/seq.xml"), 2, r"seq\.xml: sequence name$", OUTSIDE),
]


@pytest.mark.parametrize("case", CLIP_CASES, ids=[c.id for c in CLIP_CASES])
def test_clip_paths_stay_inside(case, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("OMNIBENCH_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("OMNIBENCH_DATA", raising=False)
    monkeypatch.chdir(tmp_path)
    _check(case, tmp_path, monkeypatch, capsys)


ALLOWED = [
    ("COCO file_name with ..", _coco(lambda i: f"../outside/{i:06d}.png"), inspect("ds/coco.json", "--allow-outside")),
    ("manifest annotation with .., allow_outside: true", _manifest("allow_outside: true\n"), inspect("ann/m.yaml")),
    ("manifest annotation with .., --allow-outside", _manifest(), inspect("ann/m.yaml", "--allow-outside")),
    ("native frames with ..", _converted("native", "n"), inspect("out/n/clip.omnibench.json", "--allow-outside")),
    ("DETRAC sequence name with ..", _detrac, inspect("ds/seq.xml", "--allow-outside")),
]


@pytest.mark.parametrize(("build", "argv"), [a[1:] for a in ALLOWED], ids=[a[0] for a in ALLOWED])
def test_an_allowed_path_outside_is_read_and_inspect_says_so(build, argv, tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("OMNIBENCH_DATA", raising=False)
    build(tmp_path, monkeypatch)
    code, out, err = run_cli([a.replace("{tmp}", str(tmp_path)) for a in argv], capsys)
    assert code == 0, err
    assert "Traceback" not in err and "error:" not in err
    warnings = [line for line in err.splitlines() if "lie outside" in line]
    assert len(warnings) == 1 and warnings[0].startswith("warning: ") and "read as allowed" in warnings[0], err
    assert "frames " in out


def test_a_path_under_the_data_root_is_read(tmp_path, monkeypatch, capsys):
    """The data root is one of the places a manifest's paths may point into (``${OMNIBENCH_DATA}`` or not)."""
    _manifest(path="${OMNIBENCH_DATA}/elsewhere/seq", annotation="../gt.txt")(tmp_path, monkeypatch)
    monkeypatch.setenv("OMNIBENCH_DATA", str(tmp_path))
    code, _, err = run_cli(["clips", "inspect", str(tmp_path / "ann" / "m.yaml")], capsys)
    assert code == 0 and "warning" not in err, err
    manifest = tmp_path / "ann" / "m.yaml"
    manifest.write_text(manifest.read_text().replace("${OMNIBENCH_DATA}/elsewhere/seq", "${OMNIBENCH_DATA}"))
    monkeypatch.setenv("OMNIBENCH_DATA", str(tmp_path / "elsewhere" / "seq"))  # gt.txt is beside the data root
    code, _, err = run_cli(["clips", "inspect", str(manifest)], capsys)
    assert code == 2 and "m.yaml: annotation" in err, err


def test_clips_add_allows_what_the_user_named(tmp_path, monkeypatch, capsys):
    """``clips add`` names the files the user gave it; when they lie outside the manifest's folder the manifest
    allows them, says so, and opens."""
    from tests.clips.clips_factory import write_images

    monkeypatch.delenv("OMNIBENCH_DATA", raising=False)
    write_images(tmp_path / "data" / "img1", 3, (64, 48), pattern="%06d.jpg", first=1)
    (tmp_path / "data" / "gt.txt").write_text("1,1,2,2,10,10,1,1,1\n")
    code, _, err = run_cli(["clips", "add", str(tmp_path / "data" / "gt.txt"), "--frames", str(tmp_path / "data" /
                            "img1"), "--fps", "10", "--out", str(tmp_path / "ann" / "m.yaml")], capsys)
    assert code == 0, err
    assert "allow_outside: true" in err and "allow_outside: true" in (tmp_path / "ann" / "m.yaml").read_text()
    code, _, err = run_cli(["clips", "inspect", str(tmp_path / "ann" / "m.yaml")], capsys)
    assert code == 0 and "read as allowed" in err, err
    code, _, err = run_cli(["clips", "add", str(tmp_path / "data" / "gt.txt"), "--frames", str(tmp_path / "data" /
                            "img1"), "--fps", "10", "--out", str(tmp_path / "data" / "m.yaml")], capsys)
    assert code == 0 and "allow_outside" not in err and "allow_outside" not in (tmp_path / "data" / "m.yaml").read_text()


def test_environment_values_of_a_manifest_use_the_one_helper():
    from omnibench.clips import loader
    from omnibench.containment import variables

    assert not hasattr(loader, "_VAR")
    assert variables.expand("${A:-x}/${B}", lambda n: "?", environ={"A": "", "B": "b"}) == "x/b"
    assert variables.expand("${A}", lambda n: f"<{n}>", environ={"A": ""}, empty_is_unset=True) == "<A>"
    assert variables.expand("${A}", lambda n: f"<{n}>", environ={"A": ""}) == ""
