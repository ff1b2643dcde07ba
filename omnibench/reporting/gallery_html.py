"""The HTML of a failure-case gallery page (:class:`~omnibench.reporting.content.GalleryPage`).

A page lives in ``gallery/`` beside ``report.html`` and shows the crops, which are files of
that folder (not embedded), so its Content-Security-Policy allows images from the page's own
origin; like the report, it allows no script. Every string passes through :func:`html.escape`.
"""

from __future__ import annotations

import posixpath

from omnibench.reporting.content import GalleryPage
from omnibench.reporting.html_page import esc, page

#: As the report's policy, with images from the page's own folder as well.
GALLERY_CSP = "default-src 'none'; img-src 'self' data:; style-src 'unsafe-inline'"

_STYLE = """<style>
.crops { display: flex; flex-wrap: wrap; gap: 10px; margin: .4em 0 1.2em; }
.crops figure { margin: 0; width: 168px; } .crops img { width: 168px; height: 168px; display: block; }
.crops figcaption { font-size: 12px; color: #333; }
.legend span.swatch { display: inline-block; width: 14px; height: 14px; border: 3px solid; margin: 0 .4em -3px 1em; }
nav.groups { display: flex; flex-wrap: wrap; gap: .3em 1em; } nav.groups a { white-space: nowrap; }
</style>"""


def gallery_html(gallery: GalleryPage, report: str = "report.html") -> str:
    """The whole page as a string; ``report`` is the report's path relative to the run directory."""
    here = posixpath.dirname(gallery.file)
    back = posixpath.relpath(report, here or ".")
    parts = [_STYLE, f'<p><a href="{esc(back)}#failure-cases">Back to the report</a></p>',
             f"<p>{esc(gallery.intro)}</p>"]
    legend = "".join(f'<span class="swatch" style="border-color: {esc(colour)}"></span>{esc(text)}'
                     for colour, text in gallery.legend)
    parts.append(f'<p class="legend">Boxes:{legend}</p>')
    for section_id, heading, groups in gallery.kinds:
        parts.append(f'<section id="{esc(section_id)}"><h2>{esc(heading)}</h2>')
        if not groups:
            parts.append("<p>None in the scored frames.</p></section>")
            continue
        links = "".join(f'<a href="#{esc(g.group_id)}">{esc(g.heading.split(":")[0])}</a>' for g in groups)
        parts.append(f'<nav class="groups">{links}</nav>')
        for group in groups:
            crops = "".join(
                f'<figure><img src="{esc(posixpath.relpath(c.file, here or "."))}" alt="{esc(c.caption)}" '
                f'width="168" height="168"><figcaption>{esc(c.caption)}</figcaption></figure>' for c in group.crops)
            parts.append(f'<h3 id="{esc(group.group_id)}">{esc(group.heading)}</h3><div class="crops">{crops}</div>')
        parts.append("</section>")
    return page(gallery.title, parts, csp=GALLERY_CSP)
