"""The root of vinenav's error classes.

Every error a user can cause (a bad file, a bad flag, a bad tree) derives from
:class:`VinenavError`; the CLI prints its message on one line and exits 2.
"""


class VinenavError(Exception):
    """Base class of every error vinenav raises on purpose."""


def one_line(text: str) -> str:
    """``text`` with every non-printable character (line breaks, tabs, NUL …) escaped as
    Python writes it (``\\n``), so a message that quotes a key, a node name or a file
    name from user input stays on one line."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
