"""The ``report``, ``compare`` and ``render`` commands (registered on the app by :mod:`omnibench.cli.root`)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from omnibench.cli.options import overwrite_option
from omnibench.clips.limits import MAX_FRAME_INDEX
from omnibench.errors import OmnibenchError


def register(app: typer.Typer) -> None:
    """Add ``report``, ``compare`` and ``render`` to ``app``."""

    @app.command()
    def report(
        run_dir: Annotated[Path, typer.Argument(help="A finished run directory.")],
        format: Annotated[list[str] | None, typer.Option("--format", help="html or md; repeat the option for both (default: both).")] = None,
    ) -> None:
        """Rebuild report.html / summary.md and figures/ of a run from its stored results (nothing is recomputed)."""
        from omnibench.reporting.report import FORMATS, build_report, report_processes
        from omnibench.rundir import RunDirectory
        from omnibench.runner.progress import RunProgress

        steps = RunProgress()
        processes = report_processes(RunDirectory(run_dir).path)  # a directory that is not a finished run: one line
        for path in build_report(run_dir, format or FORMATS, lambda what: steps.step("report", what), processes):
            typer.echo(str(path))

    @app.command()
    def compare(
        runs: Annotated[list[Path], typer.Argument(help="Two or more run directories; the first is the baseline.")],
        out: Annotated[Path | None, typer.Option("--out", help="Output file (default: compare.html or compare.md in the current folder).")] = None,
        format: Annotated[str, typer.Option("--format", help="html (a page) or md (Markdown).")] = "html",
        overwrite: Annotated[bool, overwrite_option("an existing output file")] = False,
    ) -> None:
        """Compare runs: the config diff, then the changes outside their paired interval, the rest folded away.

        An existing output file is refused unless --overwrite; a file of the runs is refused always.
        """
        from omnibench.outputs import claim_output
        from omnibench.reporting.compare import compare_runs, console_lines, write_comparison

        if format not in ("html", "md"):
            raise OmnibenchError("--format", f"unknown format {format!r} (html or md)")
        target = claim_output(out or Path(f"compare.{format}"), "the comparison", inputs=runs, overwrite=overwrite)
        comparison = compare_runs(runs)
        path = write_comparison(comparison, target, format)
        for line in console_lines(comparison, path):
            typer.echo(line)

    @app.command()
    def render(
        run_dir: Annotated[Path, typer.Argument(help="A finished run directory.")],
        clip: Annotated[str, typer.Option("--clip", help="Clip id (as in the run's report).")],
        detector: Annotated[str, typer.Option("--detector", help="Detector label whose detections are drawn.")],
        out: Annotated[Path, typer.Option(
            "--out", help="Output video: .webm (VP8, plays in browsers) or .mp4 (mp4v, desktop players).")],
        tracker: Annotated[str | None, typer.Option("--tracker", help="Tracker label (draws estimates and ids).")] = None,
        start: Annotated[int, typer.Option("--start", min=0, max=MAX_FRAME_INDEX, help="Index of the first frame drawn (0 = the clip's first frame).")] = 0,
        frames: Annotated[int | None, typer.Option("--frames", min=1, max=MAX_FRAME_INDEX,
                                                   help="Number of frames (default: to the end).")] = None,
        strip: Annotated[Path | None, typer.Option("--strip", help="Also write a PNG strip of 4 frames here.")] = None,
        clip_path: Annotated[Path | None, typer.Option("--clip-path", help="Read the clip from this annotation or manifest instead of the path the run recorded.")] = None,
        overwrite: Annotated[bool, overwrite_option("existing --out and --strip files")] = False,
    ) -> None:
        """Write an overlay video as in [P] Fig. 14: detections, centres, estimates, track ids, ground truth.

        Boxes are coloured TP / FP / FN with a legend, and every frame carries its number (docs/gallery.md).

        Existing --out and --strip files are refused unless --overwrite; the run's files and the clip's are refused
        always.
        """
        from omnibench import storage
        from omnibench.clips.clip_files import clip_files
        from omnibench.outputs import OutputTarget, claim_outputs
        from omnibench.reporting.render import load_overlay_tables, render_strip, render_video
        from omnibench.rundir import RunDirectory

        run = RunDirectory(run_dir)
        entry = run.eval_job(clip, detector)
        tables = load_overlay_tables(run, entry, tracker)
        opened = run.open_clip(clip, clip_path)
        targets = [OutputTarget(out, "the overlay video")]
        if strip is not None:
            targets.append(OutputTarget(strip, "the strip of frames"))
        source = clip_path if clip_path is not None else Path(run.clip_entry(clip).path)
        claim_outputs(targets, inputs=(run_dir, *clip_files(opened, source)), overwrite=overwrite)
        stop = None if frames is None else start + frames
        path = render_video(opened, tables, out, start=start, stop=stop)
        typer.echo(str(path))
        if strip is not None:
            typer.echo(str(storage.write_bytes(strip, render_strip(opened, tables, start=start, stop=stop))))

