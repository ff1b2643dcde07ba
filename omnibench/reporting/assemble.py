"""Assemble a run's report content from its stored results (no detection or evaluation is rerun).

The headline says what ran on what, puts the key numbers beside [P]'s reported values
(in marked reference columns) and lists what is a reconstruction; then the sections the
metric families and the run contribute ([P] Figs. 16-19, Table 1, the operating curves of a
sweep run, timing, CDnet and MOT tables, an overlay strip as in [P] Fig. 14), each a hook of
:mod:`omnibench.reporting.sections` that :func:`assemble` calls in its order.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, replace
from typing import Any

import pandas as pd

from omnibench import registry
from omnibench.config import ClipSpec
from omnibench.errors import OmnibenchError
from omnibench.evaluation.families.false_positives import fp_rate_absence
from omnibench.evaluation.results import RunEvaluation
from omnibench.plaintext import plain_text
from omnibench.reporting import tidy
from omnibench.reporting.claims_table import claims_section, verdict_items
from omnibench.reporting.content import ReportContent, TableBlock
from omnibench.reporting.overview import overview_table
from omnibench.reporting.reference import PaperReference, load_paper_reference, paper_method_key
from omnibench.reporting.sections import RunSection, SectionContext, SectionEntry, report_entries
from omnibench.reporting.sections.detection_rate import no_rate_within as _no_rate_within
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


def assemble(run: RunDirectory, *, with_strip: bool = True, step: Callable[[str], None] | None = None) -> ReportContent:
    """The report content of a run directory.

    Parameters
    ----------
    run : RunDirectory
        The opened run.
    with_strip : bool
        Draw the overlay strip (needs the clip's frames; skipped with a note when they are gone).
    step : callable, optional
        Called with ``section k/n: <hook>`` as each section hook starts, and with ``section k/n: <hook>: <what>``
        as a hook starts a longer sub-step (``SectionContext.step``: a figure, the tables it reads); the run's
        progress lines.
    """
    paper = load_paper_reference()
    ev = run.evaluation
    components = run.detector_components()
    for m in ev.methods.values():
        components.setdefault(m.detector, m.detector)
    styles = MethodStyles(list(components.items()))
    primary = primary_detector(components)
    notes = list(RECON_NOTES) + _component_notes(run) + _evaluation_notes(ev) + _failure_notes(run)
    ctx = SectionContext(run=run, evaluation=ev, styles=styles, paper=paper, primary=primary, components=components,
                         notes=notes, with_strip=with_strip)
    entries = report_entries()
    sections = []
    for k, entry in enumerate(entries, 1):
        label = f"section {k}/{len(entries)}: {_entry_name(entry)}"
        if step is not None:
            step(label)
        section = entry.hook(ctx if step is None else replace(ctx, step=_sub_step(step, label)))
        if section is not None:
            sections.append(section)
    title = run.config.report.title or f"omnibench report: {run.name}"
    status = final_status(run)
    manifest = {k: v for k, v in asdict(run.manifest).items() if k != "config"} | {"status": status}
    with_claims = bool(styles.paper)
    return ReportContent(title=title, ran=_what_ran(run, ev, status),
                         headline=_headline(ev, components, paper, primary),
                         notes=list(dict.fromkeys(notes)), sections=sections, config=run.config_mapping,
                         manifest=manifest,
                         claims=claims_section(ev) if with_claims else None,
                         overview=overview_table(ev, styles, paper.detection_rate_within_m),
                         verdicts=verdict_items(ev) if with_claims else [],
                         claims_absent="" if with_claims else NO_PAPER_METHODS)


def _entry_name(entry: SectionEntry) -> str:
    """A section's name in progress lines: its hook's name, or, for a hook named only ``section``, its key (the
    family's or the run-level section's name)."""
    name = getattr(entry.hook, "__name__", "section").strip("_")
    if name != "section":
        return name
    key = entry.key
    return f"{key.value} section" if isinstance(key, RunSection) else f"{getattr(key, 'name', key.__name__)} table"


def _sub_step(step: Callable[[str], None], label: str) -> Callable[[str], None]:
    """The ``step`` of one section's hook: its sub-steps as ``<section label>: <what>`` progress lines."""
    return lambda what: step(f"{label}: {what}")


#: Why a report has no claims section (``docs/report.md``, First screen).
NO_PAPER_METHODS = ("No claims of [P] are tested: this run has none of [P]'s methods (proposed, Con1-Con3), which "
                    "every claim compares or measures (docs/robustness.md).")


def final_status(run: RunDirectory) -> str:
    """The status the run's manifest records once this report is written.

    While the runner writes the report the manifest says ``reporting``; the run then ends
    ``failed`` when a job failed and ``finished`` otherwise, which is what the report records.
    """
    status = run.manifest.status
    if status != "reporting":
        return status
    return "failed" if run.failures else "finished"


def primary_detector(components: dict[str, str]) -> str:
    """The detector the single-method figures show: the first ``proposed``, else the first detector."""
    for label, name in components.items():
        if paper_method_key(name) == "proposed":
            return label
    return next(iter(components))


def _what_ran(run: RunDirectory, ev: RunEvaluation, status: str) -> list[tuple[str, str]]:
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
                + (f", {status} {man.finished_utc})" if man.finished_utc else ")")),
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
        ours = _pct_or(fp.fp_rate if fp is not None else math.nan, f"not computed ({fp_rate_absence(fp)})")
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


def _clip_specs(run: RunDirectory) -> list[tuple[dict[str, Any], dict[str, Any] | None]]:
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
        info = run.clip_info(clip_id)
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
                       "(RECON: [P] leaves its internals out; docs/gmm.md).")
    for t in run.config.trackers:
        if _method_kind(t.name, "trackers") == "paper":
            out.append(f"Tracker {t.display_label} ({_display(t.name, 'trackers')}): gate size, noise "
                       "model and dt are reconstructions (RECON: [P] does not give them; docs/metrics.md); tracks are "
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
    """The display name of a component as plain text (:func:`omnibench.plaintext.plain_text`), as ``list`` shows it."""
    try:
        return plain_text(getattr(registry, kind).get(name).display_name)
    except OmnibenchError:
        return name


def _method_kind(name: str, kind: str = "detectors") -> str:
    """``paper``, ``reconstruction``, ``baseline`` or ``other`` (a component no longer registered: ``other``)."""
    try:
        return str(getattr(getattr(registry, kind).get(name).cls, "method_kind", "other"))
    except OmnibenchError:
        return "other"


def _pct_or(value: float, missing: str, suffix: str = "") -> str:
    return f"{100 * value:.1f} %{suffix}" if math.isfinite(value) else missing


def _num_or(value: float, unit: str, missing: str) -> str:
    return f"{value:.2f}{unit}" if math.isfinite(value) else missing

