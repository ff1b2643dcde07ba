"""The ``baseline`` and ``check`` commands (registered on the app by :mod:`omnibench.cli.root`)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from omnibench.cli.options import overwrite_option


def register(app: typer.Typer) -> None:
    """Add ``baseline`` and ``check`` to ``app``."""

    @app.command()
    def baseline(
        run_dir: Annotated[Path, typer.Argument(help="A finished run directory.")],
        out: Annotated[Path, typer.Option("--out", help="Baseline file to write (JSON).")],
        overwrite: Annotated[bool, overwrite_option("an existing --out file (a baseline regenerated on purpose)")
                             ] = False,
    ) -> None:
        """Store a run's metrics as the baseline later runs are gated against (omnibench check).

        An existing --out file is refused unless --overwrite; a file of the run is refused always.
        """
        from omnibench.gate.baseline import Baseline
        from omnibench.outputs import claim_output

        claim_output(out, "the baseline", inputs=(run_dir,), overwrite=overwrite)
        made = Baseline.from_run(run_dir)
        path = made.save(out)
        typer.echo(f"{path}: {len(made.values)} metrics of {len({v.method for v in made.values})} methods "
                   f"from {made.source_run} ({len(made.clips)} clips)")

    @app.command()
    def check(
        run_dir: Annotated[Path, typer.Argument(help="A finished run directory.")],
        baseline: Annotated[Path, typer.Option("--baseline", help="Baseline file (omnibench baseline).")],
        rules: Annotated[Path | None, typer.Option("--rules", help="Rules YAML (tolerances; docs/gate.md).")] = None,
        out: Annotated[Path | None, typer.Option("--out", help="Write the result here as Markdown, and as JSON "
                                                 "beside it (default: gate.md and gate.json in the run).")] = None,
        overwrite: Annotated[bool, overwrite_option("existing --out files (the run's own gate.md and gate.json "
                                                    "are always replaced)")] = False,
    ) -> None:
        """Gate a run against a baseline: exit 1 when a metric got worse by more than its tolerance.

        Existing --out files are refused unless --overwrite; the run's files, the baseline and the rules are
        refused always.
        """
        from omnibench import storage
        from omnibench.gate.check import check_run
        from omnibench.gate.rules import GateRules
        from omnibench.outputs import OutputTarget, claim_outputs

        result = check_run(run_dir, baseline, GateRules.load(rules) if rules is not None else None)
        md_path = out or Path(run_dir) / "gate.md"
        targets = (OutputTarget(md_path, "the gate result"), OutputTarget(md_path.with_suffix(".json"),
                                                                         "the gate result as JSON"))
        if out is None:  # the run's own gate files: replaced by each check
            claim_outputs(targets, inputs=(baseline, rules), overwrite=True)
        else:
            claim_outputs(targets, inputs=(run_dir, baseline, rules), overwrite=overwrite)
        storage.write_text(md_path, result.to_markdown() + "\n")
        result.save(md_path.with_suffix(".json"))
        for note in result.notes:
            typer.echo(f"note: {note}")
        problems = result.problems()
        for row, n_units in zip(problems.itertuples(index=False), problems["units"].astype(int).tolist(), strict=True):
            if row.status == "missing":
                typer.echo(f"  missing: {row.method}: {row.metric} (baseline {row.baseline:.4g})")
            else:
                units = f" on {n_units} units" if n_units else ""
                typer.echo(f"  regressed: {row.method}: {row.metric}: {row.baseline:.4g} -> {row.value:.4g} "
                           f"({row.delta:+.4g}; {row.direction} is better, tolerance {row.allowed:.4g}{units})")
        typer.echo(result.headline())
        typer.echo(str(md_path))
        if not result.passed:
            raise typer.Exit(1)
