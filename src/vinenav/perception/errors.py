"""Errors raised by the row-line perception pipeline (§3.2.2)."""

from vinenav.core.errors import VinenavError


class PerceptionError(VinenavError):
    """Base class of the perception errors."""


class BoxFrameError(PerceptionError):
    """The boxes of one chain are expressed in different frames."""


class RowLinesUnavailableError(PerceptionError):
    """Averaged row lines were asked for before any sample entered the window."""
