"""The root of vinenav's error classes.

Every error a user can cause (a bad file, a bad flag, a bad tree) derives from
:class:`VinenavError`; the CLI prints its message on one line and exits 2.
"""


class VinenavError(Exception):
    """Base class of every error vinenav raises on purpose."""
