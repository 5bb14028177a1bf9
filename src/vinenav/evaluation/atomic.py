"""Write-then-rename: a file that exists is complete (campaign resumption relies on it).

Every file a campaign or a report writes goes to ``<name>.tmp-<pid>`` in the same
directory, is flushed to disk, then renamed over its final name (atomic on POSIX).
A run killed mid-write leaves at most a temporary file, never a truncated result.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from vinenav.core.errors import VinenavError


def temp_path(path: Path) -> Path:
    """The temporary sibling ``path`` is written to before the rename."""
    return path.with_name(f".{path.name}.tmp-{os.getpid()}")


def atomic_write(path: Path | str, write: Callable[[Path], object]) -> Path:
    """Call ``write(tmp)`` then rename ``tmp`` to ``path``; ``tmp`` is removed on error."""
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path(final)
    try:
        write(tmp)
        with tmp.open("rb") as f:
            os.fsync(f.fileno())
        tmp.replace(final)
    finally:
        tmp.unlink(missing_ok=True)
    return final


def atomic_write_text(path: Path | str, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def json_safe(data: Any) -> Any:
    """``data`` with every non-finite float replaced by None (JSON has no NaN)."""
    if isinstance(data, dict):
        return {k: json_safe(v) for k, v in data.items()}
    if isinstance(data, list | tuple):
        return [json_safe(v) for v in data]
    if isinstance(data, float) and not math.isfinite(data):
        return None
    return data


def atomic_write_json(path: Path | str, data: Any) -> Path:
    """Write ``data`` as indented JSON to ``path`` atomically (NaN/inf become null)."""
    text = json.dumps(json_safe(data), indent=2, allow_nan=False)
    return atomic_write_text(path, text + "\n")


class OutputDirError(VinenavError):
    """An output directory that cannot be created or written."""


def writable_dir(path: Path | str) -> Path:
    """Create ``path`` (and parents) and check that files can be written in it.

    Called before a run or a campaign starts, so an unwritable ``--out`` is a
    one-line error at once rather than a traceback after the work is done.
    """
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".write-test-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as err:
        raise OutputDirError(f"{out}: cannot write there: {err.strerror or err}") from err
    return out
