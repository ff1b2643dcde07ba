"""The sweep: section of a config: expansion into points, sampling, labels, and one-line errors (``docs/sweeps.md``)."""

from __future__ import annotations

import hashlib
import json
import textwrap
from pathlib import Path

import pytest

from omnibench.config import config_hash, load_config
from omnibench.errors import OmnibenchError
from omnibench.storage import safe_label

BASE = """
name: sw
clips:
  - synthetic: sunny
    seconds: 2
detectors:
  - name: proposed
  - name: con1
trackers:
  - name: paper_kalman
    detectors: [proposed]
"""


def config(tmp_path: Path, sweep: str, base: str = BASE) -> Path:
    path = tmp_path / "sw.yaml"
    path.write_text(textwrap.dedent(base) + textwrap.dedent(sweep))
    return path


def error_of(tmp_path: Path, sweep: str, base: str = BASE) -> str:
    with pytest.raises(OmnibenchError) as exc:
        load_config(config(tmp_path, sweep, base))
    return exc.value.one_line()


def test_a_grid_replaces_its_entry_by_every_combination_in_order(tmp_path):
    loaded = load_config(config(tmp_path, """
    sweep:
      proposed:
        grid: {var_threshold: [8, 16], detect_shadows: [false, true], min_contour_length: [7, 30]}
    """))
    labels = [d.display_label for d in loaded.detectors]
    # parameters by name (detect_shadows, min_contour_length, var_threshold), the last varying fastest
    assert labels[:3] == ["proposed[detect_shadows=false,min_contour_length=7,var_threshold=8]",
                          "proposed[detect_shadows=false,min_contour_length=7,var_threshold=16]",
                          "proposed[detect_shadows=false,min_contour_length=30,var_threshold=8]"]
    assert labels[-1] == "con1" and "proposed" not in labels and len(labels) == 9
    fifth = loaded.detectors[4]
    assert fifth.name == "proposed" and fifth.params == {"var_threshold": 8.0, "detect_shadows": True,
                                                         "min_contour_length": 7}
    assert [p.label for p in loaded.points] == labels[:8]
    assert {p.method for p in loaded.points} == {"proposed"} and {p.kind for p in loaded.points} == {"detector"}
    # the tracker attached to the swept detector follows none of its points by default, and the base does not run
    assert loaded.trackers[0].detectors == []


def test_include_base_and_trackers_true(tmp_path):
    loaded = load_config(config(tmp_path, """
    sweep:
      proposed:
        grid: {min_contour_length: [15, 30]}
        include_base: true
        trackers: true
    """))
    labels = [d.display_label for d in loaded.detectors]
    assert labels == ["proposed", "proposed[min_contour_length=15]", "proposed[min_contour_length=30]", "con1"]
    assert loaded.trackers[0].detectors == labels[:3]


def test_a_tracker_attached_to_all_detectors_keeps_the_unswept_ones(tmp_path):
    base = BASE.replace("    detectors: [proposed]\n", "")
    loaded = load_config(config(tmp_path, "sweep:\n  proposed:\n    grid: {min_contour_length: [15, 30]}\n", base))
    assert loaded.trackers[0].detectors == ["con1"]


def test_a_point_keeps_the_entry_s_other_parameters(tmp_path):
    base = BASE.replace("  - name: con1\n", "  - name: con1\n    params: {init_frames: 20, frame_threshold: 30}\n")
    loaded = load_config(config(tmp_path, "sweep:\n  con1:\n    grid: {frame_threshold: [10, 40]}\n", base))
    assert [d.params for d in loaded.detectors[1:]] == [{"init_frames": 20, "frame_threshold": 10},
                                                         {"init_frames": 20, "frame_threshold": 40}]


def test_a_tracker_sweep(tmp_path):
    loaded = load_config(config(tmp_path, "sweep:\n  paper_kalman:\n    grid: {gate_px: [20, 40]}\n"))
    assert [t.display_label for t in loaded.trackers] == ["paper_kalman[gate_px=20]", "paper_kalman[gate_px=40]"]
    assert all(t.detectors == ["proposed"] for t in loaded.trackers)
    assert [p.kind for p in loaded.points] == ["tracker", "tracker"]


LHS = """
sweep:
  con1:
    sample: latin_hypercube
    points: 8
    seed: {seed}
    space:
      update_rate: {{low: 0.01, high: 0.2, log: true}}
      background_threshold: {{low: 10, high: 90}}
      fuse: [or, and]
"""


def test_latin_hypercube_is_seeded_stratified_typed_and_bounded(tmp_path):
    a = load_config(config(tmp_path, LHS.format(seed=3))).points
    b = load_config(config(tmp_path, LHS.format(seed=3))).points
    c = load_config(config(tmp_path, LHS.format(seed=4))).points
    assert [p.params for p in a] == [p.params for p in b] != [p.params for p in c]
    assert len(a) == 8
    thresholds = [p.params["background_threshold"] for p in a]
    assert all(isinstance(v, int) and 10 <= v <= 90 for v in thresholds)
    # one point per stratum of the (log) range: the eight strata of log(rate) hold one point each
    import math

    rates = [p.params["update_rate"] for p in a]
    strata = sorted(int((math.log(r) - math.log(0.01)) / (math.log(0.2) - math.log(0.01)) * 8) for r in rates)
    assert strata == list(range(8))
    assert all(len(f"{r:.4g}") >= len(str(r)) for r in rates)  # 4 significant digits, exactly what the label says
    assert sorted(p.params["fuse"] for p in a) == ["and"] * 4 + ["or"] * 4
    assert a[0].label == (f"con1[background_threshold={thresholds[0]},fuse={a[0].params['fuse']},"
                          f"update_rate={a[0].params['update_rate']:g}]")
    reordered = LHS.format(seed=3).replace("      fuse: [or, and]\n", "").replace("    space:\n",
                                                                                "    space:\n      fuse: [or, and]\n")
    assert [p.params for p in load_config(config(tmp_path, reordered)).points] == [p.params for p in a]


def test_random_sample_drops_points_that_coincide(tmp_path):
    points = load_config(config(tmp_path, """
    sweep:
      con1:
        sample: random
        points: 20
        space: {otsu: [false, true]}
    """)).points
    assert sorted(p.label for p in points) == ["con1[otsu=false]", "con1[otsu=true]"]


def test_labels_survive_file_names_and_stay_unique(tmp_path):
    loaded = load_config(config(tmp_path, "sweep:\n  paper_kalman:\n    grid: {gate_px: [20, 40.5]}\n"))
    names = [safe_label(t.display_label) for t in loaded.trackers]
    assert len(set(names)) == 2 and all(n.replace("_", "").replace(".", "").isalnum() for n in names)
    base = BASE.replace("  - name: con1\n", "  - name: con1\n    label: proposed_min_contour_length_15_\n")
    assert "same file name 'proposed_min_contour_length_15_'" in error_of(
        tmp_path, "sweep:\n  proposed:\n    grid: {min_contour_length: [15, 30]}\n", base)


@pytest.mark.parametrize(("sweep", "expected"), [
    ("proposed:\n    grid: {var_treshold: [8]}",
     "sweep.proposed.grid.var_treshold: unknown parameter of detector 'proposed' (did you mean 'var_threshold'?)"),
    ("proposed:\n    grid: {var_threshold: [8, 12, -1]}", "sweep.proposed.grid.var_threshold[2]: Input should be "
                                                         "greater than 0 (got -1)"),
    ("proposed:\n    grid: {gmm: [fast, slow]}", "sweep.proposed.grid.gmm[1]: "),
    ("proposed:\n    grid: {var_threshold: [8, 8.0]}", "sweep.proposed.grid.var_threshold[1]: value 8.0 is listed twice"),
    ("propsed:\n    grid: {var_threshold: [8]}", "sweep.propsed: no detector or tracker is labelled 'propsed' "
                                                "(did you mean 'proposed'?)"),
    ("con1:\n    sample: random\n    points: 3\n    space: {otsu: {low: 0, high: 1}}",
     "sweep.con1.space.otsu: a range needs a numeric parameter"),
    ("con1:\n    sample: random\n    points: 3\n    space: {init_frames: {low: 0.5, high: 9}}",
     "sweep.con1.space.init_frames.low: "),
    ("con1:\n    sample: random\n    points: 3\n    space: {update_rate: {low: 0.3, high: 0.1}}",
     "sweep.con1.space.update_rate: low must be below high"),
    ("con1:\n    grid: {otsu: [true]}\n    points: 3", "sweep.con1: give either a grid or a sample"),
    ("con1:\n    sample: random\n    space: {otsu: [true]}", "sweep.con1: a sweep needs a grid, or a sample"),
    ("paper_kalman:\n    grid: {gate_px: [20]}\n    trackers: true",
     "sweep.paper_kalman.trackers: only a detector's sweep can take its trackers along"),
    ("proposed:\n    grid: {var_threshold: [1, 2, 3, 4, 5, 6, 7, 8], min_contour_length: [1, 2, 3, 4, 5, 6, 7, 8],\n"
     "           morph_iterations: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]}", "sweep: 640 points are more than the 512"),
])
def test_bad_sweeps_give_one_line_naming_the_key(tmp_path, sweep, expected):
    line = error_of(tmp_path, "sweep:\n  " + sweep + "\n")
    assert line.startswith(f"error: {tmp_path / 'sw.yaml'}: ") and expected in line and "\n" not in line


def test_a_config_without_sweep_hashes_and_runs_as_before(tmp_path):
    loaded = load_config(config(tmp_path, ""))
    dumped = loaded.config.model_dump(mode="json")
    assert dumped.pop("sweep") is None
    assert dumped.pop("robustness") is None  # no more than a sweep does, an absent robustness section changes no hash
    assert dumped.pop("classifiers") is None and dumped.pop("s2") is None  # nor absent classifier and [S2] sections
    text = json.dumps(dumped, sort_keys=True, separators=(",", ":"))
    assert config_hash(loaded.config) == loaded.hash == hashlib.sha256(text.encode()).hexdigest()
    assert loaded.detectors == loaded.config.detectors and loaded.trackers == loaded.config.trackers
    assert loaded.points == []


def test_the_sweep_takes_part_in_the_hash(tmp_path):
    one = load_config(config(tmp_path, "sweep:\n  con1:\n    grid: {otsu: [true]}\n")).hash
    two = load_config(config(tmp_path, "sweep:\n  con1:\n    grid: {otsu: [false]}\n")).hash
    assert one != two != load_config(config(tmp_path, "")).hash
