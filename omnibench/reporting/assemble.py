"""Assemble a run's report content from its stored results (no detection or evaluation is rerun).

The headline says what ran on what, puts the key numbers beside [P]'s reported values
(in marked reference columns) and lists what is a reconstruction; then one section per
figure or table family ([P] Figs. 16-19, Table 1, the operating curves of a sweep run,
timing, CDnet and MOT tables, an overlay strip as in [P] Fig. 14).
"""

from __future__ import annotations

import math
from dataclasses import asdict, replace
from typing import Any

import pandas as pd

from omnibench import registry
from omnibench.config import ClipSpec
from omnibench.errors import OmnibenchError
from omnibench.evaluation.family import family_classes
from omnibench.evaluation.results import RunEvaluation
from omnibench.reporting import tidy
from omnibench.reporting.claims_table import claims_section
from omnibench.reporting.content import ImageBlock, ReportContent, Section, TableBlock
from omnibench.reporting.figures import detection_rate, false_positives, timing, tracking
from omnibench.reporting.figures.common import RenderedFigure, class_order
from omnibench.reporting.operating_curves import operating_curves_section
from omnibench.reporting.per_clip import per_clip_section
from omnibench.reporting.positions import position_differences, with_labels
from omnibench.reporting.reference import PaperReference, load_paper_reference, paper_method_key
from omnibench.reporting.style import MethodStyles
from omnibench.rundir import ClipEntry, RunDirectory

#: The notes every report carries (definitions in ``docs/metrics.md``).
RECON_NOTES = (
    "The [P] columns and grey dotted lines are the values the paper reports for its own recordings "
    "(Sec. V); they are references, never measurements of this run.",
    "Detection rate by distance: bins and the rate definition are reconstructions ([P] Sec. V-B, Fig. 16; RECON, docs/metrics.md).",
    "False-positive rate = FP/(TP+FP): the paper gives no denominator ([P] Table 1; RECON, docs/metrics.md); its 95 % interval is a "
    "bootstrap over 1 s blocks of frames (detections of one frame and of neighbouring frames are correlated), and over "
    "the clips as well when there are at least 5 (scenes differ; docs/metrics.md, Intervals).",
    "Tracking numbers (mean |p_pred - p_det|, matching error rate) follow reconstructed definitions "
    "([P] Sec. V-B; RECON, docs/metrics.md).",
)
#: Frames after the scoring warm-up from which the overlay strip is drawn.
STRIP_SPAN_FRAMES = 300


def assemble(run: RunDirectory, *, with_strip: bool = True) -> ReportContent:
    """The report content of a run directory.

    Parameters
    ----------
    run : RunDirectory
        The opened run.
    with_strip : bool
        Draw the overlay strip (needs the clip's frames; skipped with a note when they are gone).
    """
    paper = load_paper_reference()
    ev = run.evaluation
    components = run.detector_components()
    for m in ev.methods.values():
        components.setdefault(m.detector, m.detector)
    styles = MethodStyles(list(components.items()))
    primary = primary_detector(components)
    notes = list(RECON_NOTES) + _component_notes(run) + _evaluation_notes(ev) + _failure_notes(run)
    sections = [
        _detection_rate_section(ev, styles, paper, primary),
        _false_positive_section(ev, components, styles, paper),
        *([oc] if (oc := operating_curves_section(run.path, paper)) is not None else []),
        _tracking_section(run, ev, styles, paper, notes),
        _timing_section(run, ev, styles, paper),
        *_family_sections(ev),
        per_clip_section(ev),
    ]
    if with_strip:
        sections.append(_overlay_section(run, ev, primary, notes))
    title = run.config.report.title or f"omnibench report: {run.name}"
    manifest = {k: v for k, v in asdict(run.manifest).items() if k != "config"}
    return ReportContent(title=title, ran=_what_ran(run, ev), headline=_headline(ev, components, paper, primary),
                         notes=list(dict.fromkeys(notes)), sections=sections, config=run.config_mapping,
                         manifest=manifest,
                         claims=claims_section(ev))


def primary_detector(components: dict[str, str]) -> str:
    """The detector the single-method figures show: the first ``proposed``, else the first detector."""
    for label, name in components.items():
        if paper_method_key(name) == "proposed":
            return label
    return next(iter(components))


def _what_ran(run: RunDirectory, ev: RunEvaluation) -> list[tuple[str, str]]:
    cfg, man = run.config, run.manifest
    clips = [f"{entry.clip_id} ({_clip_source(entry, spec)}; {_clip_facts(run, entry.clip_id)})"
             for entry, spec in _clip_specs(run)]
    detectors = [f"{d.display_label} = {_display(d.name)} {d.params}" for d in cfg.detectors]
    trackers = [f"{t.display_label} = {t.name} {t.params} on {', '.join(t.detectors or ['all detectors'])}"
                for t in cfg.trackers]
    sizes = sorted({f"{w}x{h}" for m in ev.methods.values() for w, h in m.timing.image_sizes})
    settings = ev.settings
    evaluation = (f"matching {settings.matching}, distance bins {settings.distance_bins_m} m, "
                  f"bootstrap {settings.bootstrap} at {settings.confidence}, "
                  f"warm-up {settings.warmup_frames} frames")
    machine = (f"{man.cpu_model} ({man.cpu_count} cores), Python {man.python}, "
               f"omnibench {man.omnibench_version}, commit {(man.git_commit or 'unknown')[:12]}")
    remap = man.remap
    machine += f", front-end remap {remap}" if remap else ""
    return [
        ("run", f"{run.name}: {cfg.description or 'no description'} (started {man.started_utc}"
                + (f", {man.status} {man.finished_utc})" if man.finished_utc else ")")),
        ("clips", "; ".join(clips) or "none"),
        ("detectors", "; ".join(detectors) or "none"),
        ("trackers", "; ".join(trackers) or "none"),
        ("processing size", ", ".join(sizes) or "unknown"),
        ("evaluation", evaluation),
        ("machine", machine),
    ]


def _headline(ev: RunEvaluation, components: dict[str, str], paper: PaperReference, primary: str) -> TableBlock:
    ref_col, src_col = "[P] reported (reference)", "[P] source"
    rows: list[dict[str, Any]] = []

    def add(quantity: str, ours: str, reference: str, section: str) -> None:
        rows.append({"quantity": quantity, "this run": ours, ref_col: reference, src_col: section})

    detectors = {m.label: m for m in tidy.detector_methods(ev)}
    if primary in detectors:
        rate, n = tidy.pooled_rate_within(detectors[primary], paper.detection_rate_within_m)
        add(f"detection rate within {paper.detection_rate_within_m:g} m, {primary} (all classes, per frame)",
            _pct_or(rate, _no_rate_within(detectors[primary], paper.detection_rate_within_m), f" (n={n})"),
            paper.detection_rate_qualitative.split(";")[0] + " (qualitative)", paper.section("detection_rate"))
    for label, m in detectors.items():
        key = paper_method_key(components.get(label, label))
        if key is None:
            continue
        fp = m.false_positives
        ours = _pct_or(fp.fp_rate, "no detections") if fp is not None else "not computed (no exhaustively annotated clip)"
        add(f"false-positive rate FP/(TP+FP), {label}", ours, f"{paper.fp_rate_percent[key]:.1f} %", paper.fp_section)
    for m in tidy.tracker_methods(ev):
        t = m.tracking
        if m.detector != primary:
            continue
        add(f"mean |p_pred - p_det|, {m.label}", _num_or(t.innovation_px if t else math.nan, " px", "not computed"),
            f"{paper.mean_position_difference_px:g} px", paper.section("mean_position_difference_px"))
        add(f"matching error rate, {m.label}", _pct_or(t.matching_error_rate if t else math.nan, "not computed"),
            f"{paper.matching_error_rate_percent:g} %", paper.section("matching_error_rate_percent"))
    for m in ev.methods.values():
        total = m.timing.stages.get(tidy.TOTAL_STAGE)
        if m.detector != primary or total is None:
            continue
        sizes = ", ".join(f"{w}x{h}" for w, h in m.timing.image_sizes)
        w, h = paper.image_size
        add(f"time per frame, {m.label}", f"{total.mean_ms:.1f} ms mean, {total.median_ms:.1f} ms median at {sizes} "
            f"on {m.timing.cpu}", f"{paper.ms_per_frame:g} ms at {w}x{h} on a {paper.machine}",
            paper.section("processing_time_ms_per_frame"))
    frame = pd.DataFrame(rows, columns=["quantity", "this run", ref_col, src_col])
    return TableBlock("headline-table", "Key numbers beside the paper's", frame,
                      "Columns marked [P] hold the paper's reported values (reference, not measured here).")


def _detection_rate_section(ev: RunEvaluation, styles: MethodStyles, paper: PaperReference, primary: str) -> Section:
    section = Section("detection-rate", "Detection rate by distance ([P] Figs. 16 and 19)")
    dr = tidy.detection_rate_table(ev, "frame")
    if dr.empty or dr["n"].sum() == 0:
        section.intro = "No ground truth with a known distance: detection rate by distance cannot be shown."
        return section
    edges = ev.settings.distance_bins_m
    if primary in set(dr["method"]):
        section.figures.append(detection_rate.detection_rate_one_method(dr, primary, styles, paper, "instance", edges))
    section.figures.append(detection_rate.detection_rate_all_methods(dr, styles, paper, "instance", edges))
    obj = tidy.detection_rate_table(ev, "object")
    if not obj.empty and obj["n"].sum() > 0:
        fig = detection_rate.detection_rate_all_methods(obj, styles, paper, "object", edges)
        section.figures.append(_renamed(fig, "detection_rate_all_methods_object", "Detection rate vs distance: all "
                                        "methods, object level"))
    section.tables.append(TableBlock("dr-table", "Detection rate per bin (frame level): rate [CI] (instances)",
                                     _dr_wide(dr, styles)))
    return section


def _false_positive_section(ev: RunEvaluation, components: dict[str, str], styles: MethodStyles,
                            paper: PaperReference) -> Section:
    section = Section("false-positives", "False-positive rate ([P] Table 1)")
    fp = tidy.false_positive_frame(ev)
    if fp.empty:
        section.intro = ("No false-positive rate: no clip of this run is exhaustively annotated "
                         "(unmatched detections could be unlabelled movers).")
        return section
    section.figures.append(false_positives.false_positive_figure(fp, components, paper, styles))
    section.tables.append(TableBlock("fp-table", "False-positive rate per method",
                                     false_positives.false_positive_table(fp, components, paper, styles),
                                     f"The [P] column is Table 1 of the paper ({paper.fp_section}), a reference."))
    return section


def _tracking_section(run: RunDirectory, ev: RunEvaluation, styles: MethodStyles, paper: PaperReference,
                      notes: list[str]) -> Section:
    section = Section("tracking", "Estimated vs detected positions ([P] Figs. 17 and 18)")
    table = tidy.tracking_table(ev)
    if table.empty:
        section.intro = "No tracker ran on a clip with ground-truth identities."
        return section
    diffs = _all_differences(run, ev, notes)
    if not diffs.empty:
        section.figures.append(tracking.position_difference_over_time(diffs, styles, paper))
        section.figures.append(tracking.position_difference_distribution(diffs, styles, paper))
    section.tables.append(TableBlock("tracking-table", "Tracking accuracy per detector + tracker", table,
                                     "Columns marked [P] are the paper's Sec. V-B values (reference)."))
    return section


def _all_differences(run: RunDirectory, ev: RunEvaluation, notes: list[str]) -> pd.DataFrame:
    parts = []
    for m in tidy.tracker_methods(ev):
        for entry in run.eval_jobs():
            if entry.detector != m.detector or m.tracker not in entry.trackers:
                continue
            try:
                (w, _), periodic = run.image_size(entry)
                diffs = position_differences(run.tracks(entry, m.tracker), run.detections(entry),
                                             run.matches(entry, m.tracker), float(w) if periodic else None)
            except OmnibenchError as exc:
                notes.append(f"position differences of {m.label} on {entry.clip_id} not shown: {exc.where}: {exc.what}")
                continue
            parts.append(with_labels(diffs, m.detector, m.tracker, entry.clip_id))
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def _timing_section(run: RunDirectory, ev: RunEvaluation, styles: MethodStyles, paper: PaperReference) -> Section:
    section = Section("timing", "Time per frame by stage")
    frame = tidy.timing_frame(ev)
    if frame.empty:
        warmup = ev.settings.timing_warmup_frames
        section.intro = ("No stage times were recorded: every clip is shorter than the timing warm-up "
                         f"(evaluation.timing_warmup_frames = {warmup}); see the notes." if warmup else
                         "No stage times were recorded.")
        return section
    sizes = {m.label: tuple(m.timing.image_sizes[0]) for m in ev.methods.values() if m.timing.image_sizes}
    detector_of = {m.label: m.detector for m in ev.methods.values()}
    section.figures.append(timing.timing_figure(frame, paper, run.manifest.cpu_model, sizes, styles,
                                                detector_of))
    table = tidy.timing_summary_table(ev)
    note = ("Shared stages ran once per frame for several detectors of one pass over the clip (x: jobs per "
            "measurement); each method's times hold their full cost.") \
        if "shared stages" in table and table["shared stages"].astype(bool).any() else ""
    section.tables.append(TableBlock("timing-table", "Per-frame total time", table, note))
    return section


def _family_sections(ev: RunEvaluation) -> list[Section]:
    """The section and table each metric family declares (``report``), in family order; intro only with a table."""
    methods = list(ev.methods.values())
    sections = []
    for cls in family_classes():
        spec = cls.report
        if spec is None:
            continue
        frame = cls().table(methods)
        blocks = [TableBlock(spec.table_id, spec.table_title, frame)] if not frame.empty else []
        sections.append(Section(spec.section_id, spec.section_title, spec.intro if blocks else "", tables=blocks))
    return sections


def _overlay_section(run: RunDirectory, ev: RunEvaluation, primary: str, notes: list[str]) -> Section:
    from omnibench.reporting.render import load_overlay_tables, render_strip

    section = Section("overlay", "Overlay ([P] Fig. 14)")
    entries = [e for e in run.eval_jobs() if e.detector == primary]
    if not entries:
        return section
    entry = entries[0]
    tracker = entry.trackers[0] if entry.trackers else None
    try:
        clip = run.open_clip(entry.clip_id)
        tables = load_overlay_tables(run, entry, tracker)
        start = min(ev.settings.warmup_frames, max(clip.info.num_frames - 1, 0))
        png = render_strip(clip, tables, frames=4, start=start, stop=start + STRIP_SPAN_FRAMES)
    except OmnibenchError as exc:
        notes.append(f"overlay strip not drawn: {exc.where}: {exc.what}")
        return section
    who = f"{primary}{' + ' + tracker if tracker else ''}"
    section.images.append(ImageBlock(
        "overlay_strip", f"Overlay: {who} on {entry.clip_id}",
        "Green: detection boxes; red dots: detected centres (p_det); white crosses: estimated positions (p_est) with "
        "track ids; small grey crosses: coasting tracks; yellow: ground-truth boxes with class. Write the full video with: omnibench render RUN_DIR "
        f"--clip {entry.clip_id} --detector {primary}{' --tracker ' + tracker if tracker else ''} --out overlay.mp4",
        png))
    return section


def _clip_specs(run: RunDirectory) -> list[tuple[ClipEntry, ClipSpec | None]]:
    """The run's clips (``jobs.json``) with their config entries when they line up one to one.

    The runner keeps the config's clip order; when a clip failed to open it is missing
    from ``jobs.json`` and its config entry can no longer be told apart, so none is given.
    """
    entries, specs = run.jobs.clips, run.config.clips
    if len(entries) == len(specs):
        return list(zip(entries, specs, strict=True))
    return [(entry, None) for entry in entries]


def _clip_source(entry: ClipEntry, spec: ClipSpec | None) -> str:
    if spec is None:
        return f"{entry.kind} {entry.path}"
    kind = "synthetic" if spec.synthetic else ("manifest" if spec.manifest else "path")
    source = spec.synthetic or spec.manifest or spec.path
    keys = ("seed", "seconds", "fps", "size", "frames") if kind == "synthetic" else ("frames",)
    extra = ", ".join(f"{k} {getattr(spec, k)}" for k in keys if getattr(spec, k) is not None)
    return f"{kind} {source}{'; ' + extra if extra else ''}"


def _clip_facts(run: RunDirectory, clip_id: str) -> str:
    """Projection, size, length and annotation of a clip, read from its annotation (frames are not decoded)."""
    try:
        info = run.open_clip(clip_id).info
    except OmnibenchError as exc:
        return f"clip files not available: {exc.what}"
    w, h = info.frame_size
    return (f"{info.projection} {w}x{h}, {info.num_frames} frames at {info.fps:g} fps, "
            f"{'exhaustive' if info.exhaustive else 'not exhaustive'} annotation, "
            f"{'with' if info.has_track_ids else 'without'} track ids")


def _component_notes(run: RunDirectory) -> list[str]:
    out = []
    for d in run.config.detectors:
        if _method_kind(d.name) == "reconstruction":
            out.append(f"Detector {d.display_label} is a reconstruction: {_display(d.name)} "
                       "(spec section 2, RECON).")
    for t in run.config.trackers:
        if _method_kind(t.name, "trackers") == "paper":
            out.append(f"Tracker {t.display_label} ({_display(t.name, 'trackers')}): gate size, noise "
                       "model and dt are reconstructions (spec section 5, register items 8-10, RECON); tracks are "
                       "reported once confirmed by n_init associations and deleted after max_coast misses (RECON).")
    return out


def _evaluation_notes(ev: RunEvaluation) -> list[str]:
    out: list[str] = []
    for m in ev.methods.values():
        out += m.notes
        if m.false_positives is not None and m.false_positives.note:
            out.append(f"{m.label}: false positives: {m.false_positives.note}")
        if m.tracking is not None and m.tracking.note:
            out.append(f"{m.label}: tracking: {m.tracking.note}")
    return out


def _failure_notes(run: RunDirectory) -> list[str]:
    return [f"failed: {f.component} on clip {f.clip} (job {f.job}): {f.error}" for f in run.failures]


def _display(name: str, kind: str = "detectors") -> str:
    try:
        return getattr(registry, kind).get(name).display_name
    except OmnibenchError:
        return name


def _method_kind(name: str, kind: str = "detectors") -> str:
    """``paper``, ``reconstruction``, ``baseline`` or ``other`` (a component no longer registered: ``other``)."""
    try:
        return str(getattr(getattr(registry, kind).get(name).cls, "method_kind", "other"))
    except OmnibenchError:
        return "other"


def _dr_wide(dr: pd.DataFrame, styles: MethodStyles) -> pd.DataFrame:
    rows = []
    for method in styles.ordered(list(dict.fromkeys(dr["method"]))):
        part = dr[dr["method"] == method]
        for cls in class_order(part["cls"]):
            row: dict[str, Any] = {"method": method, "class": cls}
            for r in part[part["cls"] == cls].sort_values("bin_lo_m").itertuples(index=False):
                row[f"{r.bin_lo_m:g}-{r.bin_hi_m:g} m"] = _cell_rate(r.rate, r.ci_lo, r.ci_hi, r.n, r.units, r.unit)
            rows.append(row)
    return pd.DataFrame(rows)


def _cell_rate(rate: float, lo: float, hi: float, n: int, units: int, unit: str) -> str:
    """``rate [lo, hi] (instances)``; without an interval (too few units) its number of units instead."""
    if n == 0 or not math.isfinite(rate):
        return ""
    if math.isfinite(lo) and math.isfinite(hi):
        return f"{rate:.2f} [{lo:.2f}, {hi:.2f}] ({int(n)})"
    return f"{rate:.2f} ({int(n)}; no CI: n = {int(units)} {unit}{'' if units == 1 else 's'})"


def _no_rate_within(method, max_m: float) -> str:
    """Why there is no detection rate within ``max_m``: no distances at all (uncalibrated camera), or none that near."""
    bins = method.detection_rate.get("all", {})
    total, unknown = bins.get("all"), bins.get("unknown")
    if total is not None and total.frame.total and unknown is not None and unknown.frame.total == total.frame.total:
        return ("distances unknown (no camera calibration: give the clip's manifest a camera block with height_m "
                "and a calibration, docs/formats.md)")
    return f"no ground truth within {max_m:g} m"


def _pct_or(value: float, missing: str, suffix: str = "") -> str:
    return f"{100 * value:.1f} %{suffix}" if math.isfinite(value) else missing


def _num_or(value: float, unit: str, missing: str) -> str:
    return f"{value:.2f}{unit}" if math.isfinite(value) else missing


def _renamed(fig: RenderedFigure, name: str, title: str) -> RenderedFigure:
    return replace(fig, name=name, title=title)

