"""omnibench compare leads with the config diff, then the changes outside their paired interval, then the rest.

Two small runs of one hand-made clip with eight objects (three vehicles, five small pedestrians) differ in one
parameter of the proposed detector, ``min_contour_length``, set so high that the pedestrians' contours are
dropped in a third of their frames while the vehicles' are kept: the pedestrians' detection rate falls on the
same objects in both runs, which a paired interval over the shared objects resolves, and the vehicles' does not
move.
"""

from __future__ import annotations

import math
import re
import textwrap
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from omnibench.cli import app
from omnibench.evaluation.bootstrap import cell_rng
from omnibench.evaluation.paired import UnitCounts, paired_difference
from omnibench.reporting.compare import compare_runs, write_comparison
from omnibench.reporting.config_diff import NOT_SET, config_diff
from tests.reporting.scene_runs import cache_at, settings_block, write_scene_clip

# (track id, class, start x, y, w, h, speed px/frame, intensity, distance m), as scene_runs.OBJECTS
OBJECTS = ((1, "vehicle", 20.0, 30.0, 40.0, 22.0, 2.0, 235, 8.0),
           (2, "vehicle", 250.0, 60.0, 40.0, 22.0, -2.0, 30, 9.0),
           (3, "vehicle", 100.0, 150.0, 40.0, 22.0, 1.5, 240, 12.0),
           (4, "pedestrian", 60.0, 100.0, 8.0, 20.0, 1.0, 20, 13.0),
           (5, "pedestrian", 300.0, 120.0, 8.0, 20.0, -1.0, 250, 14.0),
           (6, "pedestrian", 400.0, 180.0, 8.0, 20.0, 1.2, 20, 16.0),
           (7, "pedestrian", 150.0, 202.0, 8.0, 20.0, -1.1, 250, 17.0),
           (8, "pedestrian", 200.0, 80.0, 8.0, 16.0, 0.8, 15, 18.0))
PEDESTRIANS = "detection rate (frame) pedestrian all"
VEHICLES = "detection rate (frame) vehicle all"


def _run(folder: Path, clip: Path, params: str) -> Path:
    from omnibench.api import run

    folder.mkdir(parents=True, exist_ok=True)
    config = folder / "paired.yaml"
    config.write_text(textwrap.dedent(f"""\
        name: paired
        clips:
          - path: {clip}
            id: crowd
        detectors:
          - name: proposed
            params: {params}
        """) + settings_block(folder).replace("bootstrap: 50", "bootstrap: 200"))
    with cache_at(folder / "cache"):
        outcome = run(config, workers=1, executor="local")
    assert outcome.status == "finished", outcome.failures
    return Path(outcome.run_dir)


@pytest.fixture(scope="module")
def paired_runs(tmp_path_factory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp("paired")
    clip = write_scene_clip(root / "clip", clip_id="crowd", scene_objects=OBJECTS)
    return _run(root / "a", clip, "{}"), _run(root / "b", clip, "{min_contour_length: 45}")


def test_config_diff_names_every_differing_key_by_its_path():
    old = {"name": "x", "detectors": [{"name": "proposed", "params": {}}], "evaluation": {"bootstrap": 50}}
    new = {"name": "y", "detectors": [{"name": "proposed", "params": {"var_threshold": 8}}, {"name": "mog2"}],
           "evaluation": {"bootstrap": 50}}
    assert [c.text() for c in config_diff(old, new)] == [
        f"detectors[0].params.var_threshold: {NOT_SET} -> 8",
        f"detectors[1].name: {NOT_SET} -> mog2",
        "name: x -> y",                                   # bookkeeping keys come last
    ]
    assert config_diff(old, old) == []


def _units(hits, totals, clips=None):
    n = len(hits)
    clips = np.array(["c"] * n if clips is None else clips, dtype=str)
    return UnitCounts(clips, np.arange(n).astype(str), np.asarray(hits), np.asarray(totals))


def test_paired_difference_known_answers():
    rng = cell_rng(0, "t")
    same = _units([3, 4, 5, 6, 7, 8], [10] * 6)
    d = paired_difference(same, same, resamples=200, confidence=0.95, rng=rng)
    assert (d.delta, d.low, d.high, d.excludes_zero) == (0.0, 0.0, 0.0, False)
    # every unit loses two of ten frames: -0.2 whatever the resample
    worse = _units([1, 2, 3, 4, 5, 6], [10] * 6)
    d = paired_difference(same, worse, resamples=200, confidence=0.95, rng=rng)
    assert d.delta == pytest.approx(-0.2) and d.low == pytest.approx(-0.2) and d.high == pytest.approx(-0.2)
    assert d.excludes_zero and d.kind == "units" and d.units == 6
    # one unit of six changes: a resample may leave it out, so the interval reaches zero
    one = _units([3, 4, 5, 6, 7, 0], [10] * 6)
    d = paired_difference(same, one, resamples=500, confidence=0.95, rng=rng)
    assert d.delta < 0 and d.high == 0.0 and not d.excludes_zero
    # too few shared units: no interval
    d = paired_difference(_units([1, 2], [2, 2]), _units([0, 0], [2, 2]), resamples=200, confidence=0.95, rng=rng)
    assert math.isnan(d.low) and d.kind == "none"


def test_paired_interval_is_narrower_than_the_unpaired_spread():
    # units that vary a lot between themselves but change little: pairing removes the between-unit spread
    g = np.random.default_rng(1)
    totals = np.full(40, 50)
    base = g.integers(5, 45, 40)
    a, b = _units(base, totals), _units(np.maximum(base - 2, 0), totals)
    d = paired_difference(a, b, resamples=400, confidence=0.95, rng=cell_rng(0, "w"))
    assert d.excludes_zero
    spread = np.std(base / 50) / math.sqrt(40)  # standard error of either rate alone
    assert d.high - d.low < 2 * 1.96 * spread / 4


def test_compare_opens_with_the_changed_parameter_and_lists_only_changes_outside_their_interval(paired_runs,
                                                                                                  tmp_path):
    a, b = paired_runs
    comparison = compare_runs([a, b])
    label = comparison.runs[1]
    changes = comparison.config_changes[label]
    assert changes[0].text() == f"detectors[0].params.min_contour_length: {NOT_SET} -> 45"
    metrics = comparison.metrics
    flagged = comparison.flagged()
    assert not flagged.empty and PEDESTRIANS in set(flagged["metric"])
    assert VEHICLES not in set(comparison.changed()["metric"])
    excludes = (metrics[f"paired low {label}"] > 0) | (metrics[f"paired high {label}"] < 0)
    assert set(flagged.index) == set(metrics.index[excludes & metrics[f"changed {label}"]])
    rest = comparison.rest()
    assert not rest.empty and not (set(rest.index) & set(flagged.index))
    assert len(flagged) + len(rest) == len(comparison.changed())
    sizes = flagged[f"size {label}"].to_numpy(float)
    assert (np.diff(sizes) <= 0).all()  # largest first
    assert not metrics[comparison.runs].isna().all(axis=1).any()  # no blank row
    html = write_comparison(comparison, tmp_path / "c.html").read_text()
    assert html.index('id="config-table"') < html.index('id="significant-table"') < html.index("<details>")
    assert html.index("<details>") < html.index('id="other-changes-table"')

    result = CliRunner().invoke(app, ["compare", str(a), str(b), "--out", str(tmp_path / "c.md"), "--format", "md"])
    assert result.exit_code == 0, result.output
    print(result.output)
    lines = result.output.splitlines()
    assert lines[2] == f"  detectors[0].params.min_contour_length: {NOT_SET} -> 45"  # the parameter first
    count = re.search(r"^(\d+) change\(s\) outside the paired 95 % interval", result.output, re.M)
    assert count and int(count.group(1)) == len(flagged)
    start = lines.index(count.group(0) + ", largest first:")
    listed = [ln for ln in lines[start + 1:] if ln.startswith("  ")]
    assert len(listed) == len(flagged)  # the count line and the rows it lists agree
    assert listed[0].startswith(f"  {flagged.iloc[0]['method']}: {flagged.iloc[0]['metric']}: ")
    assert all(re.search(r"\([-+]\d+\.\d+ pp; interval \[[-+]\d+\.\d+, [-+]\d+\.\d+\] pp\)$", ln) for ln in listed)
    assert f"{len(rest)} other change(s) inside their paired interval or without one" in result.output
