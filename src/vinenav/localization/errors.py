"""Errors raised by localization."""

from vinenav.core.errors import VinenavError


class LocalizationError(VinenavError):
    """A localization set-up mistake (GNSS fusion without a geodetic origin, bad sizes)."""
