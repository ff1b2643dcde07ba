"""The generic table of a metric family: the section and table it declares (``MetricFamily.report``).

Every registered family with a ``report`` gets its section at :data:`FAMILY_TABLES_ORDER`, in
family order, unless one of its hooks draws that table itself (``section_of(..., draws_table=True)``).
The section holds the family's :meth:`~omnibench.evaluation.family.MetricFamily.table` over the
run's methods, and its intro only when that table has rows.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial

from omnibench.evaluation.family import MetricFamily
from omnibench.reporting.content import Section, TableBlock
from omnibench.reporting.sections.contract import FAMILY_TABLES_ORDER, SectionContext, SectionEntry, draws_own_table


def family_table_section(family: type[MetricFamily], ctx: SectionContext) -> Section | None:
    """The section ``family`` declares with its table over the run's methods (None without a ``report``)."""
    spec = family.report
    if spec is None:
        return None
    frame = family().table(list(ctx.evaluation.methods.values()))
    blocks = [TableBlock(spec.table_id, spec.table_title, frame)] if not frame.empty else []
    return Section(spec.section_id, spec.section_title, spec.intro if blocks else "", tables=blocks)


def table_entries(families: Sequence[type[MetricFamily]]) -> list[SectionEntry]:
    """The generic-table entries of ``families`` (in their order) that declare a table and draw none of their own."""
    return [SectionEntry(family, FAMILY_TABLES_ORDER, partial(family_table_section, family), draws_table=True)
            for family in families if family.report is not None and not draws_own_table(family)]
