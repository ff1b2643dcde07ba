"""One self-contained HTML page from a :class:`~omnibench.reporting.content.ReportContent`.

Figures are embedded as base64 PNG (``data:`` URLs), the style sheet is inline, and the
page loads nothing else, so ``report.html`` can be mailed or attached to a CI run.
Every string that comes from a config, a clip or a result passes through
:func:`html.escape`; the page also carries a Content-Security-Policy that forbids
scripts, so an injected ``<script>`` could not run even if it slipped through.
"""

from __future__ import annotations

import base64
import html
import json
from typing import Any

from omnibench.reporting.claims_table import VERDICT_MEANINGS
from omnibench.reporting.content import ImageBlock, ReportContent, Section, TableBlock, format_cell
from omnibench.reporting.figures.common import RenderedFigure

#: Scripts, frames, fonts and remote images are all forbidden; images only from data: URLs.
CSP = "default-src 'none'; img-src data:; style-src 'unsafe-inline'"

_STYLE = """
body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0 auto; max-width: 1240px;
       padding: 1.2em 1.5em; color: #111; background: #fff; }
h1 { font-size: 1.5em; margin: .2em 0 .4em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
#overview h2, #verdicts h2 { margin-top: .6em; font-size: 1.15em; } #overview caption { display: none; }
.table-wrap { max-width: 100%; overflow-x: auto; margin: .6em 0 1.2em; }
table { border-collapse: collapse; font-size: 13px; }
caption { text-align: left; font-weight: 600; padding-bottom: .2em; }
th, td { border: 1px solid #bbb; padding: 3px 7px; text-align: left; vertical-align: top; }
th { background: #eee; }
th.reference, td.reference { background: #f4f4f4; color: #555; font-style: italic; border-style: dashed; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.wide { font-size: 12px; } table.wide th, table.wide td { padding: 2px 5px; }
#overview-table td { white-space: nowrap; font-variant-numeric: tabular-nums; }
#overview-table td:first-child { font-weight: 600; }
figure { margin: 1em 0; } figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { color: #444; font-size: 13px; margin-top: .3em; }
.notes li { margin: .2em 0; } .ran { margin: .4em 0 1em; } .ran dt { font-weight: 600; } .ran dd { margin: 0 0 .4em 1.2em; }
pre { background: #f6f6f6; border: 1px solid #ddd; padding: .8em; overflow-x: auto; font-size: 12px; }
details > summary { cursor: pointer; color: #0b4f8a; padding: .3em 0; }
.legend-ref { font-style: italic; color: #555; margin-top: -.8em; font-size: 12.5px; }
.badge { display: inline-block; min-width: 7.5em; text-align: center; padding: 1px 8px; border-radius: 10px;
         font-size: 12px; font-weight: 600; white-space: nowrap; }
.v-holds { background: #1a7f37; color: #fff; } .v-does_not_hold { background: #c0392b; color: #fff; }
.v-inconclusive { background: #e8a33d; color: #111; } .v-not_testable { background: #d0d4d9; color: #333; }
.verdict-counts { margin: .2em 0 .6em; } .verdict-counts .badge { margin-right: .5em; }
ul.verdict-list { list-style: none; padding: 0; margin: .3em 0; columns: 2; column-gap: 2em; }
ul.verdict-list li { margin: .15em 0; break-inside: avoid; } ul.verdict-list .source { color: #666; font-size: 12px; }
dl.verdict-legend { display: grid; grid-template-columns: repeat(4, 1fr); gap: .2em 1em; font-size: 12.5px; color: #333;
                    margin: .4em 0 .2em; } dl.verdict-legend dd { margin: .1em 0 0; }
.absent { color: #444; font-style: italic; }
nav#contents { background: #f7f8fa; border: 1px solid #dde; padding: .4em 1em; margin: 1em 0; font-size: 13px; }
nav#contents h2 { border: 0; margin: .2em 0; font-size: 1em; }
nav#contents ol { columns: 3; column-gap: 2em; margin: .2em 0; padding-left: 1.4em; }
nav#contents li { break-inside: avoid; } nav#contents ol ol { columns: 1; font-size: 12px; padding-left: 1em; }
a { color: #0b4f8a; text-decoration: none; } a:hover { text-decoration: underline; }
"""

#: Tables with more columns than this are set smaller (``table.wide``) so that they fit the page.
WIDE_TABLE_COLUMNS = 9


def esc(value: Any) -> str:
    """HTML-escape any value (quotes included)."""
    return html.escape("" if value is None else str(value), quote=True)


def render_html(content: ReportContent) -> str:
    """The whole report page as a string.

    It opens with the per-method table and the verdicts of [P]'s claims as badges with their
    legend (or the line saying why the run has none), then a table of contents of every section
    and figure; the resolved config and the manifest close it, folded (``docs/report.md``).
    """
    body: list[tuple[str, str, list[tuple[str, str]]]] = []  # (id, title, figures) of every section, in page order
    parts = []
    if content.overview is not None:
        parts.append(f'<section id="overview"><h2>{esc(content.overview.title)}</h2>{table_html(content.overview)}'
                     "</section>")
        body.append(("overview", content.overview.title, []))
    parts.append(_verdicts(content))
    body.append(("verdicts", "Verdicts on [P]'s claims", []) if content.verdicts else ("claims-absent", "Claims of [P]",
                                                                                       []))
    sections = ([content.claims] if content.claims is not None and not content.claims.empty else [])
    rest = [s for s in content.sections if not s.empty]
    summary = [("summary", "Summary: what ran, key numbers beside [P]'s, notes", [])]
    body += [_entry(s) for s in sections] + summary + [_entry(s) for s in rest]
    body += [("config", "Resolved config", []), ("manifest", "Manifest", [])]
    parts.append(_contents(body))
    parts += [_section(s) for s in sections]
    parts.append(_summary(content))
    parts += [_section(s) for s in rest]
    parts.append(_folded("config", "Resolved config", content.config))
    parts.append(_folded("manifest", "Manifest", content.manifest))
    return page(content.title, parts)


def _entry(section: Section) -> tuple[str, str, list[tuple[str, str]]]:
    """A section's line of the table of contents: its id, title and the ids and titles of its figures."""
    return section.section_id, section.title, [(f"fig-{f.name}", f.title) for f in section.figures]


def _verdicts(content: ReportContent) -> str:
    """The verdict badges: counts, one line per claim, the legend; or the line saying why there are none."""
    if not content.verdicts:
        return f'<p id="claims-absent" class="absent">{esc(content.claims_absent)}</p>'
    counts = {v: sum(item.verdict == v for item in content.verdicts) for v in VERDICT_MEANINGS}
    summary = "".join(f'{badge(v, f"{n} {v}")}' for v, n in counts.items() if n)
    items = "".join(f'<li>{badge(item.verdict)} <a href="#claim-{esc(item.claim_id)}">{esc(item.claim)}</a> '
                    f'<span class="source">{esc(item.source)}</span></li>' for item in content.verdicts)
    legend = "".join(f"<div><dt>{badge(v)}</dt><dd>{esc(meaning)}</dd></div>" for v, meaning in VERDICT_MEANINGS.items())
    return (f'<section id="verdicts"><h2>Verdicts on [P]\'s claims</h2><div class="verdict-counts">{summary}</div>'
            f'<ul class="verdict-list">{items}</ul><dl class="verdict-legend">{legend}</dl></section>')


def badge(verdict: str, text: str | None = None) -> str:
    """A verdict as a coloured badge (``holds`` green, ``does_not_hold`` red, ``inconclusive`` amber, ...)."""
    known = verdict in VERDICT_MEANINGS
    title = f' title="{esc(VERDICT_MEANINGS[verdict])}"' if known else ""
    cls = f"badge v-{verdict}" if known else "badge"
    return f'<span class="{cls}"{title}>{esc(verdict if text is None else text)}</span>'


def _contents(entries: list[tuple[str, str, list[tuple[str, str]]]]) -> str:
    """The table of contents: a link to every section and, under it, to its figures."""
    items = []
    for anchor, title, figures in entries:
        sub = "".join(f'<li><a href="#{esc(f)}">{esc(t)}</a></li>' for f, t in figures)
        items.append(f'<li><a href="#{esc(anchor)}">{esc(title)}</a>{f"<ol>{sub}</ol>" if sub else ""}</li>')
    return f'<nav id="contents"><h2>Contents</h2><ol>{"".join(items)}</ol></nav>'


def _folded(anchor: str, title: str, value: object) -> str:
    """A JSON value under a heading, folded away in ``<details>`` (open it to read)."""
    text = json.dumps(value, indent=2, sort_keys=True, default=str)
    return (f'<section id="{esc(anchor)}"><h2>{esc(title)}</h2><details><summary>show {esc(title.lower())} '
            f"({text.count(chr(10)) + 1} lines of JSON)</summary><pre>{esc(text)}</pre></details></section>")


def comparison_page(runs: list[str], tables: list[TableBlock], figures: list[RenderedFigure]) -> str:
    """The page of ``omnibench compare``: the runs, the tables, the overlaid curves."""
    items = "".join(f"<li>{esc(r)}</li>" for r in runs)
    parts = [f'<section id="runs"><h2>Runs</h2><ol class="runs">{items}</ol>'
             "<p>The first run is the baseline; deltas are run minus baseline.</p></section>"]
    parts.append('<section id="compare-tables"><h2>Metrics</h2>' + "".join(table_html(t) for t in tables) + "</section>")
    if figures:
        parts.append('<section id="compare-figures"><h2>Curves</h2>' + "".join(figure_html(f) for f in figures)
                     + "</section>")
    return page("omnibench comparison: " + " vs ".join(r.split(": ", 1)[-1] for r in runs), parts)


def page(title: str, body: list[str], csp: str = CSP) -> str:
    """A complete self-contained HTML document around already-escaped ``body`` parts, under policy ``csp``."""
    head = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f'<meta http-equiv="Content-Security-Policy" content="{esc(csp)}">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{esc(title)}</title><style>{_STYLE}</style></head><body>",
        f"<h1>{esc(title)}</h1>",
    ]
    return "\n".join([*head, *body, "</body></html>\n"])


def table_html(block: TableBlock) -> str:
    """A table in a box that scrolls sideways if it must; ``[P]`` columns are marked as reference columns.

    Cells of the block's ``badges`` columns are verdict badges; the claims table's rows get the
    ids ``claim-<id>`` the first screen links to; a table of more than :data:`WIDE_TABLE_COLUMNS`
    columns is set smaller.
    """
    df = block.frame
    ref = ["reference" if "[P]" in str(c) else "" for c in df.columns]
    badges = [str(c) in block.badges for c in df.columns]
    ids = list(df["id"]) if block.table_id == "claims-table" and "id" in df.columns else None
    head = "".join(f'<th{_cls(r)} scope="col">{esc(c)}</th>' for c, r in zip(df.columns, ref, strict=True))
    rows = []
    for i, values in enumerate(df.itertuples(index=False, name=None)):
        cells = "".join(
            f"<td{_cls(' '.join(filter(None, (r, _num_class(v)))))}>"
            f"{badge(format_cell(v)) if b and format_cell(v) in VERDICT_MEANINGS else esc(format_cell(v))}</td>"
            for v, r, b in zip(values, ref, badges, strict=True))
        row_id = f' id="claim-{esc(ids[i])}"' if ids is not None else ""
        rows.append(f"<tr{row_id}>{cells}</tr>")
    note = f'<p class="legend-ref">{esc(block.note)}</p>' if block.note else ""
    wide = ' class="wide"' if len(df.columns) > WIDE_TABLE_COLUMNS else ""
    if block.collapsed:
        return (f"<details><summary>{esc(block.title)}</summary>"
                f'<div class="table-wrap"><table id="{esc(block.table_id)}"{wide}><thead><tr>{head}</tr></thead>'
                f'<tbody>{"".join(rows)}</tbody></table></div>{note}</details>')
    return (f'<div class="table-wrap"><table id="{esc(block.table_id)}"{wide}><caption>{esc(block.title)}</caption>'
            f"<thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table></div>{note}")


def figure_html(fig: RenderedFigure) -> str:
    """A figure embedded as a base64 PNG, with its caption."""
    return _png_figure(fig.name, fig.title, fig.caption, fig.png)


def image_html(image: ImageBlock) -> str:
    """A non-figure PNG (overlay strip) embedded like a figure."""
    return _png_figure(image.name, image.title, image.caption, image.png)


def _summary(content: ReportContent) -> str:
    ran = "".join(f"<dt>{esc(k)}</dt><dd>{esc(v)}</dd>" for k, v in content.ran)
    notes = "".join(f"<li>{esc(n)}</li>" for n in content.notes)
    return (f'<section id="summary"><h2>Summary</h2><dl class="ran">{ran}</dl>{table_html(content.headline)}'
            f'<ul class="notes">{notes}</ul></section>')


def _section(section: Section) -> str:
    body = [f'<section id="{esc(section.section_id)}"><h2>{esc(section.title)}</h2>']
    if section.intro:
        body.append(f"<p>{esc(section.intro)}</p>")
    if section.links:
        body.append('<ul class="links">' + "".join(f'<li><a href="{esc(link.href)}">{esc(link.text)}</a></li>'
                                                   for link in section.links) + "</ul>")
    body += [figure_html(f) for f in section.figures]
    body += [image_html(i) for i in section.images]
    body += [table_html(t) for t in section.tables]
    body.append("</section>")
    return "\n".join(body)


def _png_figure(name: str, title: str, caption: str, png: bytes) -> str:
    data = base64.b64encode(png).decode("ascii")
    return (f'<figure id="fig-{esc(name)}"><img alt="{esc(title)}" src="data:image/png;base64,{data}">'
            f"<figcaption><strong>{esc(title)}.</strong> {esc(caption)}</figcaption></figure>")


def _cls(name: str) -> str:
    return f' class="{name}"' if name else ""


def _num_class(value: Any) -> str:
    return "num" if isinstance(value, int | float) and not isinstance(value, bool) else ""

