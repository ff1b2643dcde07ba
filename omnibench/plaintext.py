"""Docstring text for display: the reStructuredText markup of numpydoc docstrings taken out.

Component summaries and parameter descriptions are read from docstrings (:mod:`omnibench.registry`), which keep
their numpydoc markup for the API documentation. What ``omnibench list`` prints, and what the report shows of a
component, is the same text as a reader sees it: ``T_h`` reads T_h, a role such as :class:`~a.b.Name` reads Name,
a link `text <target>`_ reads text.
"""

from __future__ import annotations

import re

__all__ = ["plain_text"]

#: ``:role:`text``` and ``:domain:role:`text```; the role is dropped, the text kept.
_ROLE = re.compile(r":[A-Za-z][\w+-]*(?::[A-Za-z][\w+-]*)?:`([^`]+)`")
#: A hyperlink reference `` `text <target>`_ `` (also anonymous, ``__``).
_LINK = re.compile(r"`([^`<]+?)\s*<[^`>]+>`__?")
#: Inline literals ````text````.
_LITERAL = re.compile(r"``(.+?)``")
#: A named reference `` `text`_ `` or interpreted text `` `text` `` (the default role).
_INTERPRETED = re.compile(r"(?<![`\w])`([^`]+)`_{0,2}(?![`\w])")
#: Strong ``**text**`` and emphasis ``*text*`` (only around text that starts and ends with a non-space).
_STRONG = re.compile(r"(?<![\w*])\*\*(\S(?:.*?\S)?)\*\*(?![\w*])")
_EMPHASIS = re.compile(r"(?<![\w*])\*(\S(?:[^*]*?\S)?)\*(?![\w*])")
#: Where escaped characters wait while the marks are removed (Unicode private-use area).
_ESCAPED = 0xE000


def _role_text(match: re.Match[str]) -> str:
    """The text of a role: the label of ``label <target>``, else the target, its ``~`` prefix shortened to the
    last dotted part."""
    text = match.group(1)
    labelled = re.fullmatch(r"(.+?)\s*<[^<>]+>", text)
    if labelled:
        return labelled.group(1)
    if text.startswith("~"):
        return text[1:].rsplit(".", 1)[-1]
    return text.removeprefix("!")


def plain_text(text: str) -> str:
    """``text`` without its reStructuredText inline markup, for display.

    Parameters
    ----------
    text : str
        A docstring line or paragraph (a summary, a parameter description) in numpydoc's reStructuredText.

    Returns
    -------
    str
        The same words: roles (``:class:`X```), links, inline literals, interpreted text, strong and
        emphasis marks removed, their text kept; an escaped character (``\\*``) unescaped. Text without
        markup comes back unchanged.
    """
    parts = _LITERAL.split(text)  # odd parts are the contents of literals: kept verbatim
    return "".join(part if i % 2 else _plain_outside_literals(part) for i, part in enumerate(parts))


def _plain_outside_literals(text: str) -> str:
    # escaped characters (``\\*``) stand in the private-use area while the marks are removed, then come back bare
    out = re.sub(r"\\([\\`*_|])", lambda m: chr(_ESCAPED + ord(m.group(1))), text)
    out = _ROLE.sub(_role_text, out)
    out = _LINK.sub(r"\1", out)
    out = _INTERPRETED.sub(r"\1", out)
    out = _STRONG.sub(r"\1", out)
    out = _EMPHASIS.sub(r"\1", out)
    return re.sub("[\ue000-\ue07f]", lambda m: chr(ord(m.group(0)) - _ESCAPED), out)
