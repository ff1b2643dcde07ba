"""What a report says, independent of its format (HTML page or Markdown summary).

The report builder assembles a :class:`ReportContent` from a run's stored results;
:mod:`omnibench.reporting.html_page` and :mod:`omnibench.reporting.markdown` turn the
same content into ``report.html`` and ``summary.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from omnibench.reporting.figures.common import RenderedFigure


@dataclass(frozen=True)
class TableBlock:
    """A table with an HTML id (tests and links find it by id).

    Columns whose name contains ``[P]`` hold the paper's values and are marked as
    reference columns in every format. A ``collapsed`` table is folded away in HTML
    (``<details>``, opened by a click on its title).
    """

    table_id: str
    title: str
    frame: pd.DataFrame
    note: str = ""
    #: Columns whose cells are verdicts (``holds`` ...), shown as coloured badges in HTML.
    badges: tuple[str, ...] = ()
    collapsed: bool = False


@dataclass(frozen=True)
class ImageBlock:
    """A PNG image that is not a matplotlib figure (the overlay strip)."""

    name: str
    title: str
    caption: str
    png: bytes


@dataclass(frozen=True)
class Link:
    """A link to another place of the report (``#section-id``) or to a page beside it (``gallery/x.html``)."""

    href: str
    text: str


@dataclass(frozen=True)
class Crop:
    """One image of a gallery page, a file of the report folder.

    Parameters
    ----------
    file : str
        Its path relative to the report folder (``gallery/proposed/fn-...jpg``).
    caption : str
        Clip, frame number and distance.
    jpeg : bytes
        The encoded image.
    """

    file: str
    caption: str
    jpeg: bytes


@dataclass(frozen=True)
class CropGroup:
    """The crops of one (kind, class, distance bin) of a gallery page, under their heading."""

    group_id: str
    heading: str
    crops: tuple[Crop, ...]


@dataclass(frozen=True)
class GalleryPage:
    """A page of its own beside the report: one method's failure cases (``docs/gallery.md``).

    Parameters
    ----------
    file : str
        Its path relative to the report folder (``gallery/proposed.html``).
    title : str
        Page title.
    intro : str
        What the crops are and how they were chosen.
    legend : tuple of (str, str)
        Box colour (CSS) and its meaning.
    kinds : tuple of (str, str, tuple of CropGroup)
        ``(section id, heading, groups)`` per kind of failure.
    """

    file: str
    title: str
    intro: str
    legend: tuple[tuple[str, str], ...]
    kinds: tuple[tuple[str, str, tuple[CropGroup, ...]], ...]


@dataclass(frozen=True)
class VerdictItem:
    """One claim of [P] on the report's first screen: its verdict beside the claim.

    Parameters
    ----------
    claim_id : str
        The claim's id in ``metrics.json`` (``claims``).
    claim : str
        The claim as [P] makes it.
    source : str
        Where [P] makes it (``[P] Table 1, Sec. V-C``).
    verdict : str
        One of ``holds``, ``does_not_hold``, ``inconclusive``, ``not_testable``.
    """

    claim_id: str
    claim: str
    source: str
    verdict: str


@dataclass
class Section:
    """One section of the report: text, then its figures, images and tables."""

    section_id: str
    title: str
    intro: str = ""
    figures: list[RenderedFigure] = field(default_factory=list)
    images: list[ImageBlock] = field(default_factory=list)
    tables: list[TableBlock] = field(default_factory=list)
    #: Links shown under the intro (to another section or a page beside the report).
    links: list[Link] = field(default_factory=list)
    #: Pages written beside the report (the failure-case galleries), linked from ``links``.
    pages: list[GalleryPage] = field(default_factory=list)

    @property
    def empty(self) -> bool:
        """True when the section has nothing to show (not even a sentence saying why)."""
        return not (self.intro or self.figures or self.images or self.tables or self.links)


@dataclass
class ReportContent:
    """The whole report.

    Parameters
    ----------
    title : str
        Page title.
    ran : list of (str, str)
        What ran on what: (item, description) pairs for the headline.
    headline : TableBlock
        Key numbers beside the paper's reference values.
    notes : list of str
        What is a reconstruction, what could not be computed and why.
    sections : list of Section
        One per figure or table family.
    config : dict
        The resolved config.
    manifest : dict
        The run manifest without the config (it is shown separately).
    claims : Section or None
        [P]'s claims with their computed verdicts (None when the run has none of [P]'s methods).
    overview : TableBlock or None
        The per-method headline table the report opens with (``overview.overview_table``).
    verdicts : list of VerdictItem
        Each claim's verdict, shown under the overview (empty without a claims section).
    claims_absent : str
        Why there is no claims section (empty when there is one).
    """

    title: str
    ran: list[tuple[str, str]]
    headline: TableBlock
    notes: list[str]
    sections: list[Section]
    config: dict[str, Any]
    manifest: dict[str, Any]
    claims: Section | None = None
    overview: TableBlock | None = None
    verdicts: list[VerdictItem] = field(default_factory=list)
    claims_absent: str = ""

    def figures(self) -> list[RenderedFigure]:
        """Every figure of every section, in order."""
        return [f for s in self.sections for f in s.figures]

    def pages(self) -> list[GalleryPage]:
        """Every page written beside the report, in order."""
        return [p for s in self.sections for p in s.pages]


def format_cell(value: Any) -> str:
    """A table cell as text: empty for missing values, 4 significant digits for floats."""
    if value is None or (isinstance(value, float) and pd.isna(value)):
        return ""
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)
