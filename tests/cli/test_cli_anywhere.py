"""The command line's conveniences: ``--debug`` anywhere, ``list KIND NAME`` and ``--json``, a did-you-mean for every
unknown key of a config, a clip manifest or a rules file, and errors at the key that is wrong."""

from __future__ import annotations

import json
import textwrap

import pytest

from omnibench import registry
from omnibench.cli import main
from omnibench.cli.entry import debug_anywhere
from omnibench.config import Config
from omnibench.errors import model_keys, unknown_key
from omnibench.plaintext import plain_text

CONFIG = """
name: t
clips:
  - {synthetic: sunny, seed: 1, seconds: 2}
detectors:
  - name: proposed
  - name: mog2
trackers:
  - {name: paper_kalman, detectors: [proposed]}
evaluation:
  warmup_frames: 3
"""


def run_cli(capsys, args: list[str]) -> tuple[int, str, str]:
    try:
        main(args)
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def config(tmp_path, old: str = "", new: str = "", extra: str = "") -> str:
    text = textwrap.dedent(CONFIG)
    if old:
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "cfg.yaml"
    path.write_text(text + textwrap.dedent(extra))
    return str(path)


# --debug -------------------------------------------------------------------------------------------------------------

def test_debug_is_moved_out_of_any_place_before_the_end_of_options():
    assert debug_anywhere(["run", "c.yaml", "--debug"]) == (["run", "c.yaml"], True)
    assert debug_anywhere(["--debug", "list", "detectors"]) == (["list", "detectors"], True)
    assert debug_anywhere(["list", "detectors"]) == (["list", "detectors"], False)
    assert debug_anywhere(["evaluate", "--", "--debug"]) == (["evaluate", "--", "--debug"], False)


@pytest.mark.parametrize("where", ["before", "after"])
def test_debug_before_or_after_the_command_shows_the_traceback(tmp_path, capsys, where):
    path = config(tmp_path, "warmup_frames", "warmup_frame")
    args = ["--debug", "validate", path] if where == "before" else ["validate", path, "--debug"]
    code, _, err = run_cli(capsys, args)
    assert code == 2
    assert "Traceback (most recent call last)" in err
    assert err.splitlines()[-1] == f"error: {path}: evaluation.warmup_frame: unknown key (did you mean 'warmup_frames'?)"


def test_without_debug_the_error_is_one_line(tmp_path, capsys):
    path = config(tmp_path, "warmup_frames", "warmup_frame")
    code, out, err = run_cli(capsys, ["validate", path])
    assert (code, out) == (2, "")
    assert err == f"error: {path}: evaluation.warmup_frame: unknown key (did you mean 'warmup_frames'?)\n"


def test_a_usage_error_with_debug_after_the_command_names_the_command(capsys):
    code, _, err = run_cli(capsys, ["validate", "--bogus", "--debug"])
    assert code == 2
    assert err.splitlines()[-1] == "error: omnibench validate: No such option: --bogus"


# list ----------------------------------------------------------------------------------------------------------------

def test_list_one_detector_shows_it_alone(capsys):
    code, out, _ = run_cli(capsys, ["list", "detectors", "mog2"])
    assert code == 0
    assert out.startswith("mog2  MOG2")
    assert "var_threshold" in out and "proposed" not in out.split("\n", 1)[0]
    for other in registry.detectors.names():
        if other != "mog2":
            assert not any(line.startswith(other + " ") for line in out.splitlines()), other


@pytest.mark.parametrize("kind", ["detectors", "trackers", "metrics"])
def test_list_json_holds_every_component_with_its_parameters(capsys, kind):
    code, out, _ = run_cli(capsys, ["list", kind, "--json"])
    assert code == 0
    listed = json.loads(out)
    reg = getattr(registry, kind)
    assert [e["name"] for e in listed] == reg.names()
    for entry, info in zip(listed, reg.infos(), strict=True):
        assert entry["summary"] == plain_text(info.summary)  # the docstring's line without its RST markup
        assert [p["name"] for p in entry["params"]] == [p.name for p in info.params]
        assert [p["type"] for p in entry["params"]] == [p.type_repr for p in info.params]


def test_list_one_component_as_json_is_one_object_with_its_defaults(capsys):
    code, out, _ = run_cli(capsys, ["list", "detectors", "mog2", "--json"])
    assert code == 0
    entry = json.loads(out)
    assert entry["name"] == "mog2" and entry["method_kind"] == "baseline"
    assert entry["origin"] == registry.detectors.get("mog2").origin
    defaults = {p["name"]: p["default"] for p in entry["params"]}
    assert defaults["history"] == 500 and defaults["learning_rate"] is None and defaults["detect_shadows"] is True


def test_list_presets_json_names_every_preset(capsys):
    from omnibench.clips.synth import presets

    code, out, _ = run_cli(capsys, ["list", "presets", "sunny", "--json"])
    assert code == 0
    assert json.loads(out) == {"name": "sunny", "summary": presets.describe()["sunny"]}


def test_list_an_unknown_component_suggests_the_closest(capsys):
    code, out, err = run_cli(capsys, ["list", "detectors", "mgo2"])
    assert (code, out) == (2, "")
    assert err == "error: list detectors mgo2: unknown detector 'mgo2' (did you mean 'mog2'?)\n"


# unknown keys and where errors point ---------------------------------------------------------------------------------

@pytest.mark.parametrize(("old", "new", "extra", "key", "meant"), [
    ("warmup_frames", "warmup_frame", "", "evaluation.warmup_frame", "warmup_frames"),
    ("seed: 1,", "sede: 1,", "", "clips[0].sede", "seed"),
    ("- name: mog2", "- name: mog2\n    parms: {}", "", "detectors[1].parms", "params"),
    ("detectors: [proposed]}", "detectors: [proposed], lable: k}", "", "trackers[0].lable", "label"),
    ("", "", "report: {formts: [html]}\n", "report.formts", "formats"),
    ("", "", "executor: {wrokers: 2}\n", "executor.wrokers", "workers"),
    ("", "", "output: {run_dir: x}\n", "output.run_dir", "runs_dir"),
    ("", "", "sweep: {proposed: {grd: {var_threshold: [8, 16]}}}\n", "sweep.proposed.grd", "grid"),
    ("", "", "robustness: {readngs: []}\n", "robustness.readngs", "readings"),
    ("", "", "evalution: {}\n", "evalution", "evaluation"),
])
def test_every_unknown_config_key_gets_a_did_you_mean(tmp_path, capsys, old, new, extra, key, meant):
    path = config(tmp_path, old, new, extra)
    code, _, err = run_cli(capsys, ["validate", path])
    assert code == 2
    assert err == f"error: {path}: {key}: unknown key (did you mean {meant!r}?)\n"


@pytest.mark.parametrize(("old", "new", "key", "what"), [
    ("- name: mog2", "- name: mgo2", "detectors[1].name", "unknown detector 'mgo2' (did you mean 'mog2'?)"),
    ("{name: paper_kalman,", "{name: paper_kalmn,", "trackers[0].name",
     "unknown tracker 'paper_kalmn' (did you mean 'paper_kalman'?)"),
    ("- name: mog2", "- name: mog2\n    params: {histroy: 3}", "detectors[1].params.histroy",
     "unknown parameter of detector 'mog2' (did you mean 'history'?)"),
])
def test_a_component_error_points_at_the_key_that_is_wrong(tmp_path, capsys, old, new, key, what):
    path = config(tmp_path, old, new)
    code, _, err = run_cli(capsys, ["validate", path])
    assert code == 2
    assert err == f"error: {path}: {key}: {what}\n"


def test_a_clip_manifest_key_gets_a_did_you_mean(tmp_path, monkeypatch):
    from omnibench.clips import open_manifest
    from omnibench.errors import OmnibenchError

    monkeypatch.delenv("OMNIBENCH_DATA", raising=False)
    (tmp_path / "m.yaml").write_text("id: x\ndata_source: X\nformat: mot\npath: x\nprojection: equirect\nexhaustive: false\nclas_map: {}\n")
    with pytest.raises(OmnibenchError) as caught:
        open_manifest(tmp_path / "m.yaml")
    assert caught.value.where == f"{tmp_path / 'm.yaml'}: clas_map"
    assert caught.value.what == "unknown key (did you mean 'class_map'?)"


def test_a_rules_file_key_gets_a_did_you_mean(tmp_path):
    from omnibench.errors import OmnibenchError
    from omnibench.gate import GateRules

    (tmp_path / "r.yaml").write_text("rules:\n  - match: x\n    ab: 1\n")
    with pytest.raises(OmnibenchError, match=r"rules\[0\]\.ab: unknown key \(did you mean 'abs'\?\)$"):
        GateRules.load(tmp_path / "r.yaml")


def test_model_keys_follow_lists_dicts_and_optional_sections():
    assert "warmup_frames" in model_keys(Config, ("evaluation", "x"))
    assert "seed" in model_keys(Config, ("clips", 0, "x"))
    assert "grid" in model_keys(Config, ("sweep", "proposed", "x"))
    assert "readings" in model_keys(Config, ("robustness", "x"))
    assert model_keys(Config, ("x",)) == sorted(Config.model_fields)
    assert model_keys(Config, ("name", "x")) == []


def test_unknown_key_lists_the_keys_when_none_is_close():
    assert unknown_key("zzz", ["b", "a"]) == "unknown key (keys: a, b)"
    assert unknown_key("zzz", []) == "unknown key"
    assert unknown_key("bb", ["a", "b"]) == "unknown key (did you mean 'b'?)"
