"""Errors of the behavior-tree engine.

Every malformed tree is reported as a :class:`TreeError` before the first tick; its
message is one line carrying the file, the XML line and the node path, so the CLI
can print it as is (DESIGN.md §7: bad input → one line, exit 2).
"""

from __future__ import annotations

from vinenav.core.errors import VinenavError, one_line


class TreeError(VinenavError):
    """A tree that cannot be loaded or run: unknown node, bad port, bad structure ...

    Attributes:
        message: what is wrong, without the location.
        file: the XML file (``"<string>"`` for XML given as text), or ``None``.
        line: 1-based XML line of the offending element, or ``None``.
        node_path: ``Tree/Parent/Node`` path of the offending node, or ``""``.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        node_path: str = "",
    ) -> None:
        self.message = " ".join(str(message).split())
        self.file = file
        self.line = line
        self.node_path = node_path
        super().__init__(one_line(self._format()))

    def _format(self) -> str:
        where = " ".join(self.file.split()) if self.file is not None else "<tree>"
        if self.line is not None:
            where = f"{where}:{self.line}"
        if self.node_path:
            return f"{where}: {self.node_path}: {self.message}"
        return f"{where}: {self.message}"


class MissingServiceError(TreeError):
    """A node asked the :class:`~vinenav.bt.context.BtContext` for a service it does not hold."""


class PortError(TreeError):
    """A port read or write failed at run time (missing value, bad conversion, unknown port)."""
