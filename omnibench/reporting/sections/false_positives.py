"""The report's false-positive section ([P] Table 1): our FP/(TP+FP) per detector beside the paper's column.

The denominator is a reconstruction ([P] Table 1 gives none; RECON, ``docs/metrics.md``,
``false_positives``).
"""

from __future__ import annotations

from omnibench.evaluation.families.false_positives import FalsePositives
from omnibench.reporting import tidy
from omnibench.reporting.content import Section, TableBlock
from omnibench.reporting.figures.false_positives import false_positive_figure, false_positive_table
from omnibench.reporting.sections.contract import SectionContext, section_of


@section_of(FalsePositives, order=20)
def false_positive_section(ctx: SectionContext) -> Section:
    """The FP-rate figure and table; a sentence instead when no clip is exhaustively annotated."""
    components, styles, paper = ctx.components, ctx.styles, ctx.paper
    section = Section("false-positives", "False-positive rate ([P] Table 1)")
    fp = tidy.false_positive_frame(ctx.evaluation)
    if fp.empty:
        section.intro = ("No false-positive rate: no clip of this run is exhaustively annotated "
                         "(unmatched detections could be unlabelled movers).")
        return section
    section.figures.append(false_positive_figure(fp, components, paper, styles))
    section.tables.append(TableBlock("fp-table", "False-positive rate per method",
                                     false_positive_table(fp, components, paper, styles),
                                     f"The [P] column is Table 1 of the paper ({paper.fp_section}), a reference."))
    return section
