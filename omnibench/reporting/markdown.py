"""``summary.md``: the report's text and tables for terminals and CI logs.

Same content as ``report.html`` (:class:`~omnibench.reporting.content.ReportContent`): the
per-method table, [P]'s claims (or why there are none), then the rest; verdicts as plain words,
figures as links into ``figures/``; the resolved config and manifest are left to the
HTML page and ``manifest.json``. Reference columns (the paper's values) keep their
``[P]`` heading.
"""

from __future__ import annotations

from omnibench.reporting.content import ReportContent, Section, TableBlock, format_cell


def md_text(value: object) -> str:
    """Text safe inside a Markdown table cell or list item (pipes, newlines, HTML brackets)."""
    text = format_cell(value)
    return (text.replace("\\", "\\\\").replace("|", "\\|").replace("\r", " ").replace("\n", " ")
            .replace("<", "&lt;").replace(">", "&gt;"))


def table_markdown(block: TableBlock) -> str:
    """A GitHub-style pipe table with its title (and note) above it."""
    df = block.frame
    lines = [f"**{md_text(block.title)}**", ""]
    if block.note:
        lines += [f"_{md_text(block.note)}_", ""]
    lines.append("| " + " | ".join(md_text(c) for c in df.columns) + " |")
    lines.append("|" + "|".join("---" for _ in df.columns) + "|")
    for values in df.itertuples(index=False, name=None):
        lines.append("| " + " | ".join(md_text(v) for v in values) + " |")
    return "\n".join(lines)


def render_markdown(content: ReportContent, figures_dir: str = "figures") -> str:
    """The summary as Markdown text."""
    out = [f"# {md_text(content.title)}", ""]
    if content.overview is not None:
        out += [table_markdown(content.overview), ""]
    if content.claims is not None and not content.claims.empty:
        out += _section_markdown(content.claims, figures_dir) + [""]
    elif content.claims_absent:
        out += [f"_{md_text(content.claims_absent)}_", ""]
    out += [f"- **{md_text(k)}**: {md_text(v)}" for k, v in content.ran]
    out += ["", table_markdown(content.headline), ""]
    out += [f"- {md_text(n)}" for n in content.notes]
    for section in content.sections:
        if section.empty:
            continue
        out += [""] + _section_markdown(section, figures_dir)
    out.append("")
    return "\n".join(out)


def _section_markdown(section: Section, figures_dir: str) -> list[str]:
    """A section: its heading, intro, figure and image links, and tables."""
    out = [f"## {md_text(section.title)}", ""]
    if section.intro:
        out += [md_text(section.intro), ""]
    for link in section.links:
        out.append(f"- [{md_text(link.text)}]({link.href})")
    for fig in section.figures:
        out.append(f"- figure: [{md_text(fig.title)}]({figures_dir}/{fig.name}.png) "
                   f"([svg]({figures_dir}/{fig.name}.svg))")
    for image in section.images:
        out.append(f"- image: [{md_text(image.title)}]({figures_dir}/{image.name}.png)")
    for table in section.tables:
        out += ["", table_markdown(table)]
    return out


def comparison_markdown(runs: list[str], tables: list[TableBlock]) -> str:
    """The comparison as Markdown: the runs (baseline first) and the tables."""
    out = ["# omnibench comparison", ""]
    out += [f"{i}. {md_text(r)}" for i, r in enumerate(runs, start=1)]
    out += ["", "The first run is the baseline; deltas are run minus baseline."]
    for table in tables:
        out += ["", table_markdown(table)]
    out.append("")
    return "\n".join(out)
