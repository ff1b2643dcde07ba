"""The report's overlay strip ([P] Fig. 14): a few frames of the primary detector (and its tracker) drawn over.

The strip needs the clip's frames; when they are gone the section stays empty and a note says why.
``omnibench render`` writes the full video.
"""

from __future__ import annotations

from omnibench.containment import command_line
from omnibench.errors import OmnibenchError
from omnibench.reporting.content import ImageBlock, Section
from omnibench.reporting.sections.contract import RunSection, SectionContext, section_of

#: Frames after the scoring warm-up from which the overlay strip is drawn.
STRIP_SPAN_FRAMES = 300


@section_of(RunSection.OVERLAY, order=80)
def overlay_section(ctx: SectionContext) -> Section | None:
    """Four frames of the primary detector's first job; None when the report is built without the strip."""
    if not ctx.with_strip:
        return None
    from omnibench.reporting.render import load_overlay_tables, render_strip

    run, ev, primary, notes = ctx.run, ctx.evaluation, ctx.primary, ctx.notes
    section = Section("overlay", "Overlay ([P] Fig. 14)")
    entries = [e for e in run.eval_jobs() if e.detector == primary]
    if not entries:
        return section
    entry = entries[0]
    tracker = entry.trackers[0] if entry.trackers else None
    try:
        clip = run.open_clip(entry.clip_id)
        ctx.step(f"drawing 4 frames of {entry.clip_id}")
        tables = load_overlay_tables(run, entry, tracker)
        start = min(ev.settings.warmup_frames, max(clip.info.num_frames - 1, 0))
        png = render_strip(clip, tables, frames=4, start=start, stop=start + STRIP_SPAN_FRAMES)
    except OmnibenchError as exc:
        notes.append(f"overlay strip not drawn: {exc.where}: {exc.what}")
        return section
    who = f"{primary}{' + ' + tracker if tracker else ''}"
    command = command_line("omnibench", "render", "RUN_DIR", "--clip", entry.clip_id, "--detector", primary,
                           *(("--tracker", tracker) if tracker else ()), "--out", "overlay.webm")
    section.images.append(ImageBlock(
        "overlay_strip", f"Overlay: {who} on {entry.clip_id}",
        "Green: detections on an object (TP); vermilion: detections on no object (FP); pale green: duplicate "
        "detections; yellow: ground truth found; sky blue: ground truth missed (FN); grey: not scored (warm-up, "
        "ignored). Red dots: detected centres (p_det); white crosses: estimated positions (p_est) with track ids; "
        f"small grey crosses: coasting tracks. Write the full video with: {command}", png))
    return section
