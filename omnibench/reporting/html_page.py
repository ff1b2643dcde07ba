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

from omnibench.reporting.content import ImageBlock, ReportContent, Section, TableBlock, format_cell
from omnibench.reporting.figures.common import RenderedFigure

#: Scripts, frames, fonts and remote images are all forbidden; images only from data: URLs.
CSP = "default-src 'none'; img-src data:; style-src 'unsafe-inline'"

_STYLE = """
body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0 auto; max-width: 1100px;
       padding: 1.5em; color: #111; background: #fff; }
h1 { font-size: 1.6em; margin-bottom: .2em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: .6em 0 1.2em; font-size: 13px; }
th, td { border: 1px solid #bbb; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #eee; }
th.reference, td.reference { background: #f4f4f4; color: #555; font-style: italic; border-style: dashed; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1em 0; } figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { color: #444; font-size: 13px; margin-top: .3em; }
.notes li { margin: .2em 0; } .ran { margin: .4em 0 1em; } .ran dt { font-weight: 600; } .ran dd { margin: 0 0 .4em 1.2em; }
pre { background: #f6f6f6; border: 1px solid #ddd; padding: .8em; overflow-x: auto; font-size: 12px; }
.legend-ref { font-style: italic; color: #555; }
"""


def esc(value: Any) -> str:
    """HTML-escape any value (quotes included)."""
    return html.escape("" if value is None else str(value), quote=True)


def render_html(content: ReportContent) -> str:
    """The whole report page as a string."""
    parts = [_section(content.claims)] if content.claims is not None and not content.claims.empty else []
    parts.append(_summary(content))
    parts += [_section(s) for s in content.sections if not s.empty]
    parts.append('<section id="config"><h2>Resolved config</h2>')
    parts.append(f"<pre>{esc(json.dumps(content.config, indent=2, sort_keys=True, default=str))}</pre></section>")
    parts.append('<section id="manifest"><h2>Manifest</h2>')
    parts.append(f"<pre>{esc(json.dumps(content.manifest, indent=2, sort_keys=True, default=str))}</pre></section>")
    return page(content.title, parts)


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
    """A table; columns whose name contains ``[P]`` are marked as reference columns."""
    df = block.frame
    ref = ["reference" if "[P]" in str(c) else "" for c in df.columns]
    head = "".join(f'<th{_cls(r)} scope="col">{esc(c)}</th>' for c, r in zip(df.columns, ref, strict=True))
    rows = []
    for values in df.itertuples(index=False, name=None):
        cells = "".join(f"<td{_cls(' '.join(filter(None, (r, _num_class(v)))))}>{esc(format_cell(v))}</td>"
                        for v, r in zip(values, ref, strict=True))
        rows.append(f"<tr>{cells}</tr>")
    note = f'<p class="legend-ref">{esc(block.note)}</p>' if block.note else ""
    return (f'<table id="{esc(block.table_id)}"><caption>{esc(block.title)}</caption>'
            f"<thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>{note}")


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

