"""The ``robustness:`` section of a config: which readings of [P] a run makes, refused when wrong before anything runs."""

from __future__ import annotations

import textwrap

import pytest

from omnibench.cli import main
from omnibench.config import load_config

BASE = """
name: r
clips:
  - synthetic: sunny
    seed: 1
    seconds: 5
  - synthetic: cloudy
    seed: 2
    seconds: 5
detectors:
  - name: proposed
  - name: con1
  - name: con3
"""

TUNE = """
  calibration: {synthetic: sunny, seed: 901, seconds: 5}
  tune:
    target: proposed
    methods:
      con1: {parameters: [frame_threshold, background_threshold], values: [15, 25, 35]}
      con3: {parameters: delta, values: [15, 25]}
"""


def write(tmp_path, robustness: str):
    path = tmp_path / "cfg.yaml"
    path.write_text(textwrap.dedent(BASE) + "robustness:\n" + robustness.strip("\n") + "\n")
    return path


def refused(tmp_path, capsys, robustness: str) -> str:
    with pytest.raises(SystemExit) as e:
        main(["validate", str(write(tmp_path, robustness))])
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and len(err) == 1, err
    return err[0]


def test_a_config_without_the_section_makes_every_rescoring_reading_and_keeps_its_hash(tmp_path):
    plain = tmp_path / "plain.yaml"
    plain.write_text(textwrap.dedent(BASE))
    loaded = load_config(plain)
    assert loaded.config.robustness is None
    rob = loaded.config.robustness_settings
    assert rob.rescore and rob.readings == []
    explicit = load_config(write(tmp_path, "  rescore: true"))
    assert explicit.hash != loaded.hash  # a written section is part of the config; an absent one hashes as before


def test_a_valid_section_loads(tmp_path, capsys):
    loaded = load_config(write(tmp_path, "  readings: [fps_25, width_640, tuned_thresholds]" + TUNE))
    rob = loaded.config.robustness_settings
    assert rob.readings == ["fps_25", "width_640", "tuned_thresholds"]
    assert rob.tune.methods["con3"].parameters == ["delta"]  # one name may be written as a string
    assert rob.calibration.seed == 901
    main(["validate", str(write(tmp_path, "  readings: [fps_25, width_640, tuned_thresholds]" + TUNE))])
    out = capsys.readouterr().out
    assert "re-run: fps_25, width_640, tuned_thresholds" in out


def test_an_unknown_reading_id_is_refused_with_a_suggestion(tmp_path, capsys):
    line = refused(tmp_path, capsys, "  readings: [fps_25, width_604]")
    assert line.endswith("robustness.readings[1]: unknown re-run reading 'width_604' (did you mean 'width_640'?)")


def test_a_rescoring_reading_in_the_rerun_list_is_refused(tmp_path, capsys):
    line = refused(tmp_path, capsys, "  readings: [iou_0.5]")
    assert "robustness.readings[0]: 'iou_0.5' is a re-scoring reading, which every run makes" in line


def test_a_reading_listed_twice_is_refused(tmp_path, capsys):
    assert "listed twice" in refused(tmp_path, capsys, "  readings: [fps_25, fps_25]")


def test_a_calibration_clip_with_a_scored_seed_is_refused_in_one_line(tmp_path, capsys):
    line = refused(tmp_path, capsys, "  readings: [tuned_thresholds]" + TUNE.replace("seed: 901", "seed: 2"))
    assert line.startswith("error: ") and line.endswith(
        "robustness.calibration.seed: seed 2 is also a scored clip's seed; the calibration clip must never be "
        "scored (choose another seed)")


def test_tuned_thresholds_needs_its_sections(tmp_path, capsys):
    line = refused(tmp_path, capsys, "  readings: [tuned_thresholds]")
    assert "robustness.calibration: the tuned_thresholds reading needs a calibration section" in line


@pytest.mark.parametrize(("tune", "message"), [
    (TUNE.replace("target: proposed", "target: propsed"),
     "robustness.tune.target: no detector labelled 'propsed' (did you mean 'proposed'?)"),
    (TUNE.replace("con3: {", "con2: {"), "robustness.tune.methods.con2: no detector labelled 'con2'"),
    (TUNE.replace("[frame_threshold, background_threshold]", "[frame_treshold]"),
     "unknown parameter of detector 'con1' (did you mean 'frame_threshold'?)"),
    (TUNE.replace("[15, 25, 35]", "[15, 25, 300]"), "robustness.tune.methods.con1.values[2]"),
    (TUNE.replace("[15, 25, 35]", "[15, 25, 15]"), "robustness.tune.methods.con1.values[2]: value 15 is listed twice"),
    (TUNE.replace("con3: {", "proposed: {").replace("delta", "var_threshold"),
     "robustness.tune.methods.proposed: 'proposed' is the target"),
])
def test_a_wrong_tune_section_names_its_key(tmp_path, capsys, tune, message):
    assert message in refused(tmp_path, capsys, "  readings: [tuned_thresholds]" + tune)


def test_unknown_keys_of_the_section_are_refused(tmp_path, capsys):
    assert "robustness.rescorer: unknown key" in refused(tmp_path, capsys, "  rescorer: false")
