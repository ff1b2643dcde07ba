"""Config loading: interpolation, validation, and one-line errors for broken configs."""

from __future__ import annotations

import json
import textwrap

import pytest

from omnibench import registry
from omnibench.cli import main
from omnibench.config import load_config
from tests.foundation.dummy_plugin import DummyDetector


@pytest.fixture(autouse=True)
def dummy_registered():
    registry.detectors.names()  # load the built-ins first
    registry.detectors.add("dummy", DummyDetector, origin="tests")
    yield
    registry.detectors._components.pop("dummy", None)


VALID = """
name: t
clips:
  - synthetic: sunny
    seconds: 5
detectors:
  - name: dummy
    params: {threshold: 0.3}
  - name: dummy
    label: dummy-b
executor: {kind: local, workers: 1}
"""


def write(tmp_path, text: str, name: str = "cfg.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def test_valid_config_loads_with_defaults(tmp_path):
    loaded = load_config(write(tmp_path, VALID))
    cfg = loaded.config
    assert loaded.name == "t" and len(loaded.hash) == 64
    assert cfg.detectors[0].params == {"threshold": 0.3}
    assert cfg.detectors[1].display_label == "dummy-b"
    assert cfg.evaluation.distance_bins_m[-1] == 35.0 and cfg.evaluation.matching == "centre_in_box"
    assert cfg.executor.workers == 1


def test_hash_changes_with_content_not_with_formatting(tmp_path):
    a = load_config(write(tmp_path, VALID, "a.yaml")).hash
    b = load_config(write(tmp_path, VALID.replace("{threshold: 0.3}", "\n      threshold: 0.3"), "b.yaml")).hash
    c = load_config(write(tmp_path, VALID.replace("0.3", "0.4"), "c.yaml")).hash
    assert a == b != c


def test_interpolation(tmp_path, monkeypatch):
    monkeypatch.setenv("OB_TEST_ROOT", str(tmp_path))
    (tmp_path / "m.yaml").write_text("x: 1\n")
    text = VALID.replace("- synthetic: sunny\n    seconds: 5", "- manifest: ${OB_TEST_ROOT}/m.yaml\n  - synthetic: ${OB_PRESET:-cloudy}")
    cfg = load_config(write(tmp_path, text)).config
    assert cfg.clips[0].manifest == f"{tmp_path}/m.yaml"
    assert cfg.clips[1].synthetic == "cloudy"
    monkeypatch.setenv("OB_PRESET", "dusk")
    assert load_config(write(tmp_path, text)).config.clips[1].synthetic == "dusk"


BROKEN = {
    "unknown key": (VALID + "colour: red\n", "colour", "unknown key"),
    "unknown nested key": (VALID.replace("workers: 1", "workers: 1, wrokers: 2"), "executor.wrokers", "unknown key"),
    "wrong type": (VALID.replace("workers: 1", "workers: many"), "executor.workers", "integer"),
    "unknown detector": (VALID.replace("- name: dummy\n    params", "- name: dumy\n    params"), "detectors[0]", "unknown detector 'dumy'"),
    "misspelt parameter": (VALID.replace("threshold: 0.3", "treshold: 0.3"), "detectors[0].params.treshold", "did you mean 'threshold'"),
    "parameter out of range": (VALID.replace("threshold: 0.3", "threshold: 3"), "detectors[0].params.threshold", "less than or equal to 1"),
    "missing file": (VALID.replace("synthetic: sunny", "manifest: nowhere/m.yaml"), "clips[0].manifest", "file not found"),
    "unset variable": (VALID.replace("synthetic: sunny", "manifest: ${OB_SURELY_UNSET_VAR}/m.yaml"), "clips[0].manifest", "OB_SURELY_UNSET_VAR is not set"),
    "empty list of clips": (VALID.replace("clips:\n  - synthetic: sunny\n    seconds: 5", "clips: []"), "clips", "at least 1"),
    "yaml syntax error": (VALID.replace("name: t", "name: [t"), "cfg.yaml:", "YAML syntax error"),
    "duplicate labels": (VALID.replace("label: dummy-b", "label: dummy"), "detectors[1].label", "duplicate label 'dummy'"),
    "clip with two sources": (VALID.replace("seconds: 5", "seconds: 5\n    manifest: x.yaml"), "clips[0]", "exactly one of"),
    "negative seconds": (VALID.replace("seconds: 5", "seconds: -5"), "clips[0].seconds", "greater than 0"),
    "bad bins": (VALID + "evaluation: {distance_bins_m: [0, 10, 5]}\n", "evaluation.distance_bins_m", "strictly increasing"),
    "tracker on unknown detector": (VALID + "trackers: []\n", None, None),
    "not a mapping": ("- just\n- a list\n", "cfg.yaml", "must be a mapping"),
}


@pytest.mark.parametrize("case", [k for k, v in BROKEN.items() if v[1] is not None])
def test_broken_config_gives_one_line_and_exit_2(case, tmp_path, capsys):
    text, key, message = BROKEN[case]
    path = write(tmp_path, text)
    with pytest.raises(SystemExit) as exit_info:
        main(["validate", str(path)])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ") and key in lines[0] and message in lines[0], lines[0]
    assert "Traceback" not in err


def test_missing_config_file(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["validate", str(tmp_path / "nope.yaml")])
    assert e.value.code == 2 and "config file not found" in capsys.readouterr().err


def test_debug_shows_traceback(tmp_path, capsys):
    path = write(tmp_path, BROKEN["unknown key"][0])
    with pytest.raises(SystemExit):
        main(["--debug", "validate", str(path)])
    assert "Traceback" in capsys.readouterr().err


def test_valid_config_exits_0(tmp_path, capsys):
    main(["validate", str(write(tmp_path, VALID))])
    assert "valid" in capsys.readouterr().out


def test_schema_is_json_schema(capsys):
    main(["validate", "--schema"])
    schema = json.loads(capsys.readouterr().out)
    assert schema["type"] == "object" and "clips" in schema["properties"]
    assert schema["additionalProperties"] is False


def test_version(capsys):
    main(["--version"])
    assert capsys.readouterr().out.startswith("omnibench ")


def test_every_shipped_config_validates(monkeypatch, tmp_path):
    from pathlib import Path

    monkeypatch.setenv("OMNIBENCH_DATA", str(tmp_path))  # the real-data configs only need the variable set
    configs = sorted((Path(__file__).resolve().parents[2] / "configs").glob("*.yaml"))
    assert {p.stem for p in configs} >= {"sunny", "cloudy", "quick", "paper_full", "cdnet_highway", "mot360_demo"}
    for path in configs:
        loaded = load_config(path)
        assert loaded.config.detectors, path


def test_unknown_scene_preset_is_caught_before_running(tmp_path, capsys):
    path = write(tmp_path, VALID.replace("synthetic: sunny", "synthetic: sunnny"))
    with pytest.raises(SystemExit) as e:
        main(["validate", str(path)])
    err = capsys.readouterr().err
    assert e.value.code == 2 and "clips[0].synthetic" in err and "did you mean 'sunny'" in err
