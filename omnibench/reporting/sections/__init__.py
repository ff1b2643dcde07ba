"""The sections of a run's report, one module each; :func:`omnibench.reporting.assemble.assemble` only orders them.

Adding a report section is one hook function plus its test. The hook reads a
:class:`~omnibench.reporting.sections.contract.SectionContext` (the opened run, its
evaluation, the method styles, [P]'s reference values, the primary detector, the
components, the notes it may append to) and returns a
:class:`~omnibench.reporting.content.Section`, or None to leave the section out::

    from omnibench.evaluation.families.localisation import Localisation
    from omnibench.reporting.sections.contract import SectionContext, section_of

    @section_of(Localisation, order=55)
    def box_sizes(ctx: SectionContext) -> Section | None:
        ...

The key is the metric family whose numbers the section shows (a class of
:mod:`omnibench.evaluation.families`) or, for a section of the run as a whole, a
:class:`~omnibench.reporting.sections.contract.RunSection`. ``order`` places it; the built-in
sections are, in order: detection rate (10, [P] Figs. 16 and 19), failure cases (12,
``docs/gallery.md``), false positives (20,
[P] Table 1), operating curves of a sweep run (30), tracking (40, [P] Figs. 17 and 18), timing (50),
the generic table of every family that declares one (``MetricFamily.report``, at 60 in family
order; ``draws_table=True`` on a family's hook replaces it), per clip (70) and the overlay strip
(80, [P] Fig. 14); on a tie, registration order. A hook registered outside this package (a test,
a plugin) counts once its module is imported, and
:func:`~omnibench.reporting.sections.contract.remove_section` unregisters it. Test a new section on
a real run directory (``tests/reporting/test_sections.py``): it shows in ``summary.md`` and
``report.html`` at its place.
"""

from omnibench.evaluation.family import family_classes
from omnibench.reporting.sections import (  # noqa: F401  (each module registers its hook)
    detection_rate,
    failure_cases,
    false_positives,
    family_tables,
    operating_curves,
    overlay,
    per_clip,
    s2,
    timing,
    tracking,
)
from omnibench.reporting.sections.contract import (
    RunSection,
    SectionContext,
    SectionEntry,
    SectionHook,
    ordered,
    remove_section,
    section_of,
)

__all__ = ["RunSection", "SectionContext", "SectionEntry", "SectionHook", "report_entries", "remove_section",
           "section_of"]


def report_entries() -> list[SectionEntry]:
    """The report's section entries in order: every registered hook and the generic table of every family."""
    return ordered(family_tables.table_entries(family_classes()))
