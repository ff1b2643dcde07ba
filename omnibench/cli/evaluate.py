"""The ``omnibench evaluate`` command (registered on the app by :mod:`omnibench.cli.root`).

``omnibench evaluate --gt GT --pred PRED`` scores a MOTChallenge result file against
annotations without a config: detection rate and localisation always, the
false-positive rate only when the annotation is exhaustive (otherwise it says why not),
CLEAR-MOT, IDF1 and HOTA when both sides carry identities (on annotated objects only when
the annotation is not exhaustive). Whatever it skips (metrics the annotation does not
support, predictions in frames that are not scored) is one ``note:`` line. Intervals follow :mod:`omnibench.evaluation.intervals`:
none below its minimum of independent units, whose number is shown instead.
"""

from __future__ import annotations

import dataclasses
import math
import re
from typing import TYPE_CHECKING, Annotated

import typer

from omnibench.cli.options import overwrite_option
from omnibench.clips.choices import FORMAT_NAMES, Projection
from omnibench.clips.limits import MAX_CLIP_FPS, MAX_CLIP_FRAMES, MAX_IMAGE_SIDE, check_fps
from omnibench.errors import OmnibenchError
from omnibench.evaluation.choices import DEFAULT_MATCHING, MatchingName

if TYPE_CHECKING:
    import pandas as pd

    from omnibench.clips.model import Clip
    from omnibench.evaluation.results import RunEvaluation


#: The metric families' sections, in their declared order, for the help text (the CLI does not import the
#: families to start; a test checks this list against :func:`omnibench.evaluation.family.section_names`).
FAMILY_NAMES = ("detection_rate", "motion_detection_rate", "false_positives", "lighting", "localisation", "pixel",
                "tracking", "timing")


def register(app: typer.Typer) -> None:
    """Add ``evaluate`` to ``app``."""
    app.command("evaluate")(evaluate)


def evaluate(
    gt: Annotated[str, typer.Option("--gt", help="Ground truth: a clip manifest, a MOT gt.txt or sequence folder "
                                                 "(its frames may be absent when seqinfo.ini gives imWidth and "
                                                 "imHeight; seqLength is the sequence length), or any clip omnibench "
                                                 "reads.")],
    pred: Annotated[str, typer.Option("--pred", help="MOTChallenge result file (frame,id,x,y,w,h,conf,...).")],
    format: Annotated[str | None, typer.Option("--format", help=f"Ground-truth format ({', '.join(FORMAT_NAMES)}, "
                                                               "manifest); auto-detected when omitted.")] = None,
    size: Annotated[str | None, typer.Option("--size", help="WxH of the annotated images: read the annotation "
                                                           "without its frames (any format; docs/formats.md).")] = None,
    projection: Annotated[Projection | None, typer.Option("--projection", help="Frame geometry "
                                                             "(equirect = x wraps at the width).")] = None,
    fps: Annotated[float | None, typer.Option("--fps", help=f"Frame rate, in (0, {MAX_CLIP_FPS:g}] (with --size; "
                                                            "default 30).")] = None,
    exhaustive: Annotated[bool | None, typer.Option("--exhaustive/--not-exhaustive",
                                                    help="Whether every mover is annotated (default: what the "
                                                         "annotation says).")] = None,
    matching: Annotated[MatchingName, typer.Option("--matching", help=(
        "Matching rule (default centre_in_box, as a config's evaluation.matching; docs/metrics.md)."))
                        ] = DEFAULT_MATCHING,
    metrics: Annotated[str | None, typer.Option("--metrics", help=(
        f"Comma-separated metric families to compute ({', '.join(FAMILY_NAMES)}); default all. `--metrics tracking` gives CLEAR-MOT, IDF1 "
        "and HOTA alone, as TrackEval and py-motmetrics do (docs/metrics.md)."))] = None,
    warmup: Annotated[int, typer.Option("--warmup", min=0, max=MAX_CLIP_FRAMES, help="Leading frames not scored (the detectors' warm-up).")] = 0,
    output: Annotated[str | None, typer.Option("--output", "-o", help="Also write the metrics as JSON (metrics.json layout) to this file.")] = None,
    overwrite: Annotated[bool, overwrite_option("an existing --output file")] = False,
) -> None:
    """Score a result file against annotations (no config needed).

    An existing --output file is refused unless --overwrite; the ground truth's files and --pred are refused always.
    """
    from omnibench.clips.clip_files import clip_files
    from omnibench.evaluation.api import combine, evaluate_job
    from omnibench.evaluation.files import prediction_tables
    from omnibench.evaluation.settings import EvaluationSettings
    from omnibench.outputs import claim_output

    if fps is not None:
        check_fps(fps, "--fps")
    sections = _sections(metrics)
    clip = _ground_truth(gt, format, size, projection, fps, exhaustive)
    if output:
        claim_output(output, "the metrics", inputs=(*clip_files(clip, gt), pred), overwrite=overwrite)
    for line in clip.warnings:
        typer.echo(f"warning: {line}", err=True)
    settings = EvaluationSettings(matching=matching, warmup_frames=warmup, timing_warmup_frames=0)
    image_size = clip.info.ref_size
    dets, tracks, timings = prediction_tables(pred, image_size, clip.info.periodic, clip.info.num_frames)
    job = evaluate_job(clip, dets, tracks, timings, image_size=image_size, periodic=clip.info.periodic,
                       settings=settings, pixel=None, detector_label="pred",
                       tracker_label=None if tracks is None else "tracks", with_match_table=False,
                       sections=sections)
    job.notes.extend(skipped_predictions(dets, job.frames, clip.info.clip_id))
    if sections is not None:
        job.notes.append(f"{clip.info.clip_id}: only the metric families {', '.join(sections)} computed (--metrics)")
    if tracks is not None and (sections is None or "tracking" in sections):
        job.notes.append(f"{clip.info.clip_id}: tracking: mean |p_pred - p_det| not computed: a MOTChallenge result "
                         "file carries no predicted positions")
    run = combine([job], settings, sections=sections)
    if output:
        run.save(output)
    for line in summary_lines(run):
        typer.echo(line)


def _sections(metrics: str | None) -> list[str] | None:
    """The metric families of ``--metrics`` in their declared order, or None for all of them."""
    if metrics is None:
        return None
    from omnibench.evaluation.family import known_sections

    asked = [m.strip() for m in metrics.split(",")]
    if not all(asked):
        raise OmnibenchError("--metrics", f"expected comma-separated family names, got {metrics!r}")
    return known_sections(asked, "--metrics")


def _ground_truth(gt: str, format: str | None, size: str | None, projection: Projection | None, fps: float | None,
                  exhaustive: bool | None) -> Clip:
    from omnibench.clips.formats.mot import frameless_sequence_size
    from omnibench.clips.formats.options import ReadOptions
    from omnibench.clips.loader import open_clip
    from omnibench.evaluation.files import annotations_only_clip, is_bare_mot_text

    if size is not None:
        m = re.fullmatch(r"(\d+)x(\d+)", size)
        if not m:
            raise OmnibenchError("--size", f"expected WxH such as 1280x720, got {size!r}")
        if not all(len(v) <= 6 and 1 <= int(v) <= MAX_IMAGE_SIDE for v in m.groups()):
            raise OmnibenchError("--size", f"each side must be 1 to {MAX_IMAGE_SIDE} pixels, got {size}")
        frame_size = (int(m.group(1)), int(m.group(2)))
        if is_bare_mot_text(gt, format):
            return annotations_only_clip(gt, size=frame_size, projection=projection or "perspective",
                                         fps=fps or 30.0, exhaustive=True if exhaustive is None else exhaustive)
        options = ReadOptions(projection=projection, fps=fps, exhaustive=exhaustive, without_frames=frame_size)
        clip = open_clip(gt, format=format, options=options)
        if exhaustive is not None and clip.info.exhaustive != exhaustive:
            clip.info = dataclasses.replace(clip.info, exhaustive=exhaustive)
        return clip
    frameless = frameless_sequence_size(gt) if format in (None, "mot") else None
    options = ReadOptions(projection=projection, fps=fps, exhaustive=exhaustive, without_frames=frameless)
    clip = open_clip(gt, format=format, options=options)
    if exhaustive is not None and clip.info.exhaustive != exhaustive:
        clip.info = dataclasses.replace(clip.info, exhaustive=exhaustive)
    return clip


def skipped_predictions(dets: pd.DataFrame, frames: tuple[int, int], clip_id: str) -> list[str]:
    """A note on the prediction rows in frames that are not scored (warm-up, outside the evaluated range)."""
    frame = dets["frame"].to_numpy()
    outside = (frame < frames[0]) | (frame >= frames[1])
    if not outside.any():
        return []
    if frames[1] <= frames[0]:
        return [f"{clip_id}: no frame is scored (warm-up and the annotation's evaluated range leave none): the "
                f"{int(outside.sum())} predictions are not scored"]
    return [f"{clip_id}: {int(outside.sum())} predictions in frames outside the scored frames {frames[0] + 1}.."
            f"{frames[1]} (1-based; warm-up and the annotation's evaluated range) not scored"]


def summary_lines(run: RunEvaluation) -> list[str]:
    """Human-readable summary of a :class:`~omnibench.evaluation.results.RunEvaluation`."""
    from omnibench.evaluation.detection_rate import unit_name
    from omnibench.evaluation.families.false_positives import fp_rate_absence
    from omnibench.evaluation.intervals import rate_text

    lines: list[str] = []
    for label, m in run.methods.items():
        lines.append(f"{label}: clips {', '.join(m.clips)}")
        loc = m.localisation
        if loc is not None:
            lines.append(f"  recall {_pct(loc.recall)} ({loc.matches}/{loc.instances} instances); "
                         f"mean centre error {loc.mean_centre_error_px:.2f} px; mean IoU {loc.mean_iou:.3f}")
        for cls, bins in m.detection_rate.items():
            cell = bins.get("all")
            if cell is not None and cell.frame.total:
                f, o = cell.frame, cell.object
                unit = unit_name(f)
                level = ("no object level (no track ids)" if cell.object_level_withheld else
                         f"{rate_text(o.rate, o.low, o.high, o.units, 'object')} object-level")
                lines.append(f"  detection rate {cls}: {rate_text(f.rate, f.low, f.high, f.units, unit)} "
                             f"frame-level, {level}")
        fp = m.false_positives
        absent = fp_rate_absence(fp)
        counts = (f"{fp.fp} FP on no object, {fp.tp} TP; {fp.duplicates} duplicates of a matched object not in FP, "
                  "which CLEAR's FP counts" if fp is not None else "")
        if fp is not None and absent is not None:
            lines.append(f"  false positives: FP/(TP+FP) not computed ({absent}; {counts})")
        elif fp is not None:
            rate = rate_text(fp.fp_rate, fp.fp_rate_low, fp.fp_rate_high, fp.fp_rate_units, "frame block")
            how = {"clustered": f" (interval over {fp.fp_rate_clusters} clips and their 1 s frame blocks)",
                   "units": " (interval over 1 s frame blocks)"}.get(fp.fp_rate_interval, "")
            lines.append(f"  false positives: FP/(TP+FP) {rate}{how}, {fp.fp_per_frame:.3f}/frame, "
                         f"{fp.fp_per_minute:.1f}/min ({counts})")
            if fp.note:
                lines.append(f"  note: {fp.note}")
        t = m.tracking
        if t is not None:
            innovation = (f"; mean |p_pred - p_det| {_num(t.innovation_px, '.2f')} px over {t.innovation_pairs} "
                          "associations" if t.innovation_pairs else "")
            lines.append(f"  position error {_num(t.position_error_px, '.2f')} px over {t.position_pairs} matched "
                         f"track boxes{innovation}")
        if t is not None and t.clear:
            c, h = t.clear, t.hota
            lines.append(f"  MOTA {_pct(c['mota'])}  MOTP {c['motp']:.3f} ({c['motp_unit']})  IDF1 {_pct(c['idf1'])}  "
                         f"HOTA {_pct(h['hota'])} (DetA {_pct(h['deta'])}, AssA {_pct(h['assa'])})  "
                         f"IDSW {c['idsw']}  Frag {c['frag']}  MT/PT/ML {c['mt']}/{c['pt']}/{c['ml']}")
            lines.append(f"  tracking_scope: {t.tracking_scope}"
                         + (f" ({t.dropped_predictions} track boxes on no annotated object left out)"
                            if t.tracking_scope != "all" else ""))
        lines.extend(f"  note: {n}" for n in m.notes)
    return lines


def _num(v: float, fmt: str) -> str:
    return "n/a" if v is None or not math.isfinite(v) else format(v, fmt)


def _pct(v: float | None) -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{100.0 * v:.1f}%"
