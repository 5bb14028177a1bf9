"""A minimal XML reader that keeps the line number of every element.

``xml.etree`` drops line numbers, and every :class:`~vinenav.bt.errors.TreeError`
must carry one, so BT XML is read with expat into :class:`XmlElement` records.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from xml.parsers import expat

from vinenav.bt.errors import TreeError


@dataclass(slots=True)
class XmlElement:
    """One element: tag, attributes, 1-based line, child elements (text is ignored)."""

    tag: str
    attrs: dict[str, str]
    line: int
    children: list[XmlElement] = field(default_factory=list)


def parse_xml(text: str, file: str) -> XmlElement:
    """Parse ``text`` into elements; a malformed document is a :class:`TreeError`."""
    parser = expat.ParserCreate()
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stack: list[XmlElement] = []
    roots: list[XmlElement] = []

    def start(tag: str, attrs: dict[str, str]) -> None:
        element = XmlElement(tag, dict(attrs), parser.CurrentLineNumber)
        if stack:
            stack[-1].children.append(element)
        else:
            roots.append(element)
        stack.append(element)

    def end(_tag: str) -> None:
        stack.pop()

    def no_entities(*_args: object) -> None:
        raise TreeError(
            "entity declarations are not allowed", file=file, line=parser.CurrentLineNumber
        )

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.EntityDeclHandler = no_entities
    try:
        parser.Parse(text, True)
    except expat.ExpatError as err:
        raise TreeError(
            f"malformed XML: {expat.ErrorString(err.code)} (column {err.offset + 1})",
            file=file,
            line=err.lineno,
        ) from err
    if not roots:
        raise TreeError("empty XML document", file=file, line=1)
    return roots[0]
