"""The Kalman noise parameters (trackers/noise.py): declared once, the same on every tracker and in ``omnibench list``."""

import inspect

import pytest
from typer.testing import CliRunner

from omnibench import registry
from omnibench.cli import app
from omnibench.errors import OmnibenchError
from omnibench.trackers.noise import KalmanNoise, kalman_noise, with_noise_parameters
from omnibench.trackers.paper_kalman import PaperKalmanTracker

NOISE = [n for n in inspect.signature(kalman_noise).parameters]
TRACKERS = ("paper_kalman", "sort", "s3_multi")


@pytest.mark.parametrize("name", TRACKERS)
def test_every_tracker_lists_the_noise_parameters_last_with_one_type_default_and_text(name):
    params = registry.trackers.get(name).params
    shared = {p.name: p for p in registry.trackers.get("paper_kalman").params if p.name in NOISE}
    assert [p.name for p in params[-len(NOISE):]] == NOISE == ["sigma_z", "sigma_a", "sigma_v0"]
    assert all(p == shared[p.name] for p in params[-len(NOISE):])  # type, default and description alike
    assert [p.default for p in params[-len(NOISE):]] == [1.5, 2.0, 10.0]
    for bad in ({"sigma_z": 0.0}, {"sigma_a": -1.0}, {"sigma_v0": 0.0}):
        with pytest.raises(OmnibenchError, match=next(iter(bad))):
            registry.trackers.validate(name, bad)
    made = registry.trackers.create(name, {"sigma_z": 3.0, "sigma_a": 0.5, "sigma_v0": 4.0})
    assert made.noise == KalmanNoise(sigma_z=3.0, sigma_a=0.5, sigma_v0=4.0)


def test_paper_mode_keeps_the_prediction_noise_free():
    assert PaperKalmanTracker(mode="paper", sigma_a=3.0).noise == KalmanNoise(1.5, 0.0, 10.0)


def test_list_trackers_shows_the_shared_parameters_for_every_tracker():
    result = CliRunner().invoke(app, ["list", "trackers"], terminal_width=200)
    assert result.exit_code == 0
    blocks = result.output.split("\n\n")
    for name in TRACKERS:
        (block,) = [b for b in blocks if b.lstrip().startswith(name + " ")]
        assert all(f"{p} " in block for p in NOISE)


def test_a_tracker_that_does_not_pass_the_noise_on_is_refused():
    class Broken:
        def __init__(self, level: int = 1) -> None:
            self.level = level

    Broken.__doc__ = "A tracker without **noise.\n\n    Parameters\n    ----------\n    level : int\n        A level.\n"

    with pytest.raises(TypeError, match=r"must take its own parameters and pass \*\*noise on"):
        with_noise_parameters(Broken)
