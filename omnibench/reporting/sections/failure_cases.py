"""The report's failure-case section: per detector, a gallery page of its missed objects and false detections.

The detection-rate section links here (``#failure-cases``); this section summarises, per
detector, how many instances it missed and how many detections were false on the scored
frames, and links each detector's gallery page (:mod:`omnibench.reporting.gallery`,
``docs/gallery.md``). The crops need the clip's frames: without them the section says why.
"""

from __future__ import annotations

from omnibench.reporting.content import Link, Section, TableBlock
from omnibench.reporting.sections.contract import RunSection, SectionContext, section_of

#: The section's HTML id, the target of the detection-rate section's link.
SECTION_ID = "failure-cases"
#: Its position: right after the detection rate (10).
ORDER = 12


@section_of(RunSection.FAILURE_CASES, order=ORDER)
def failure_cases_section(ctx: SectionContext) -> Section | None:
    """The galleries of every detector; None when the run scored no detector (no match tables)."""
    run, ev = ctx.run, ctx.evaluation
    detectors = ctx.styles.ordered(list(dict.fromkeys(e.detector for e in run.eval_jobs())))
    if not detectors:
        return None
    section = Section(SECTION_ID, "Failure cases: missed objects and false detections")
    if not ctx.with_strip:
        section.intro = "Not drawn: this report was built without the clips' frames."
        return section
    from omnibench.reporting.gallery import build_galleries

    galleries = build_galleries(run, detectors, ev.settings.distance_bins_m, ev.settings.seed, step=ctx.step)
    ctx.notes.extend(galleries.notes)
    section.intro = ("One page per detector with crops of the objects it missed and of its false detections, "
                     "grouped by class and distance bin, each with its clip and frame number (docs/gallery.md).")
    section.links = [Link(p.file, f"{d}: failure cases") for d, p in zip(detectors, galleries.pages, strict=True)]
    section.pages = list(galleries.pages)
    section.tables.append(TableBlock("failure-table", "Failure cases per detector (scored frames)",
                                     galleries.summary))
    return section
