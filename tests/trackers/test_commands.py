"""The ``tracker-head-on`` command prints the measured head-on survival count."""

import typer
from typer.testing import CliRunner

from omnibench.cli import trackers
from omnibench.trackers.paper_kalman import PaperKalmanTracker
from omnibench.trackers.scenarios import head_on_survival


def _app():
    app = typer.Typer()
    trackers.register(app)
    app.command("noop")(lambda: None)  # a second command keeps typer's sub-command layout
    return app


def test_head_on_command_reports_kept_runs():
    result = CliRunner().invoke(_app(), ["tracker-head-on", "--rule", "paper_direction", "--runs", "5"])
    assert result.exit_code == 0, result.output
    expected = head_on_survival(lambda: PaperKalmanTracker(candidate_rule="paper_direction"), runs=5)
    assert "rule=paper_direction" in result.output and f"kept in {expected}/5 runs" in result.output


def test_head_on_command_rejects_an_unknown_rule():
    result = CliRunner().invoke(_app(), ["tracker-head-on", "--rule", "nearest"])
    assert result.exit_code != 0
