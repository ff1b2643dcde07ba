"""The ``tracker-head-on`` command (registered on the app by :mod:`omnibench.cli.root`)."""

from __future__ import annotations

from typing import Annotated

import typer

from omnibench.trackers.choices import Assignment, CandidateRule, Mode

#: Bounds of the options: a gate wider than the 1280-px frame, or more runs than seeds worth a check, are refused.
MAX_GATE_PX = 1280.0
MAX_RUNS = 10_000


def head_on(
    rule: Annotated[CandidateRule, typer.Option(help="Rule for several candidates in the search region.")] = "direction_veto",
    mode: Annotated[Mode, typer.Option(help="Update mode of paper_kalman.")] = "kalman",
    assignment: Annotated[Assignment, typer.Option(help="greedy (oldest track first) or global (Hungarian).")] = "greedy",
    gate_px: Annotated[float, typer.Option(min=0.1, max=MAX_GATE_PX, help="Search-region half-size at W = 1280, px.")
                       ] = 15.0,
    runs: Annotated[int, typer.Option(min=1, max=MAX_RUNS, help="Seeded runs (seeds 0 .. runs-1).")] = 50,
) -> None:
    """Head-on crossing check of the paper tracker ([P] Sec. IV): in how many seeded runs paper_kalman keeps both identities."""
    from omnibench.trackers.paper_kalman import PaperKalmanTracker
    from omnibench.trackers.scenarios import head_on_survival

    kept = head_on_survival(
        lambda: PaperKalmanTracker(mode=mode, candidate_rule=rule, assignment=assignment, gate_px=gate_px), runs=runs)
    typer.echo(f"head-on crossing (6 px/frame, 0.7 px noise, gate {gate_px:g} px), paper_kalman mode={mode} "
               f"rule={rule} assignment={assignment}: identities kept in {kept}/{runs} runs")


def register(app: typer.Typer) -> None:
    """Add ``tracker-head-on`` to ``app``."""
    app.command("tracker-head-on")(head_on)
