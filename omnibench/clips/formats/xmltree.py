"""A safe, line-aware XML reader for annotation files (CVAT and the other XML formats).

Annotation XML is data, never a document with a grammar: a DOCTYPE, an entity declaration or an
external entity is refused outright (the "billion laughs" payload and external-entity reads cannot
start), text is gathered in lists (no quadratic string growth), the file is streamed through expat,
and a file larger than :data:`MAX_XML_BYTES` is refused before it is read. Every node remembers the
line it starts on, so readers can name ``<file>:LINE`` in their errors.
"""

from __future__ import annotations

import xml.parsers.expat
from dataclasses import dataclass, field
from pathlib import Path

from omnibench.errors import OmnibenchError

#: The largest annotation XML file read (2 GiB: a CVAT file of a 110-minute clip with 50 boxes per frame
#: is about 1.5 GB). Larger files are refused with a one-line error.
MAX_XML_BYTES = 2 * 1024**3


@dataclass
class XmlNode:
    """An XML element with the line it starts on, its attributes, children and text."""

    tag: str
    attrs: dict[str, str]
    line: int
    children: list[XmlNode] = field(default_factory=list)
    parts: list[str] = field(default_factory=list, repr=False)

    @property
    def text(self) -> str:
        """The element's own character data."""
        return "".join(self.parts)

    def find(self, tag: str) -> XmlNode | None:
        """The first child with this tag, or None."""
        return next((c for c in self.children if c.tag == tag), None)

    def findall(self, tag: str) -> list[XmlNode]:
        """Every child with this tag, in document order."""
        return [c for c in self.children if c.tag == tag]


class _Refused(Exception):
    """A declaration that annotation XML may not carry (raised from inside the expat callbacks)."""


def parse_xml(path: Path, kind: str, max_bytes: int = MAX_XML_BYTES) -> XmlNode:
    """Parse an annotation XML file into line-aware nodes; refuse grammars, entities and oversized files.

    Parameters
    ----------
    path : Path
        The file.
    kind : str
        What the file is, for the messages (``"CVAT XML"``, ``"UA-DETRAC XML"``).
    max_bytes : int
        The largest file accepted.

    Returns
    -------
    XmlNode
        The root element.

    Raises
    ------
    OmnibenchError
        ``<file>`` when the file is missing or too large; ``<file>:LINE`` for malformed XML, a
        DOCTYPE or entity declaration, or an empty document.
    """
    if not path.is_file():
        raise OmnibenchError(str(path), f"{kind} file not found")
    size = path.stat().st_size
    if size > max_bytes:
        raise OmnibenchError(str(path), f"{kind} file is {size / 1024**2:.0f} MiB, more than the "
                             f"{max_bytes / 1024**2:.0f} MiB an annotation file may have")
    parser = xml.parsers.expat.ParserCreate()
    stack: list[XmlNode] = []
    roots: list[XmlNode] = []

    def start(tag: str, attrs: dict[str, str]) -> None:
        node = XmlNode(tag, attrs, parser.CurrentLineNumber)
        (stack[-1].children if stack else roots).append(node)
        stack.append(node)

    def end(tag: str) -> None:
        stack.pop()

    def chars(data: str) -> None:
        if stack:
            stack[-1].parts.append(data)

    def refuse(*_args) -> None:
        raise _Refused

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = chars
    parser.StartDoctypeDeclHandler = refuse
    parser.EntityDeclHandler = refuse
    parser.ExternalEntityRefHandler = refuse
    try:
        with path.open("rb") as stream:
            parser.ParseFile(stream)
    except _Refused:
        raise OmnibenchError(f"{path}:{parser.CurrentLineNumber}", f"{kind} with a DOCTYPE or entity "
                             "declaration is refused (annotation files need neither)") from None
    except xml.parsers.expat.ExpatError as exc:
        raise OmnibenchError(f"{path}:{exc.lineno}", f"malformed XML: {xml.parsers.expat.ErrorString(exc.code)} "
                             f"(column {exc.offset + 1})") from None
    if not roots:
        raise OmnibenchError(str(path), f"{kind} file has no root element")
    return roots[0]
