"""The main tree's state from its tick trace: every node with its current status.

``/bt/trace`` on the bus (and in bags) carries, per main-BT tick that changed
something, only the changes: ``{"tick", "t_s", "changes": [[node path, from, to]]}``
(:func:`vinenav.mission.runner.trace_json`). A viewer wants the whole tree, so
:class:`BtState` folds the changes into a status per node (BT.CPP's Groot2
monitor shows the same) and :meth:`BtState.apply` returns the message the live
view sends::

    {"tick": 12, "t_s": 1.1, "changes": [["Main/Root/Nav", "INVALID", "RUNNING"]],
     "status": {"Main/Root": "RUNNING", "Main/Root/Nav": "RUNNING", ...},
     "tree": ["Root  RUNNING", "  Nav  RUNNING", ...]}

``tree`` is the tree drawn by depth (one line per node, indented two spaces per
level), readable in Foxglove's Raw Messages panel. Nodes are listed in the order
given at construction (the tree's pre-order) and then in the order first seen.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from typing import Any

from vinenav.core.errors import VinenavError

#: Status of a node that has not been ticked yet (py_trees' INVALID = BT.CPP's IDLE).
IDLE = "INVALID"

#: JSON schema of the messages on the live ``/bt/trace``.
BT_STATE_SCHEMA: dict[str, Any] = {
    "type": "object",
    "title": "vinenav.BtState",
    "properties": {
        "tick": {"type": "integer", "description": "main-BT tick (1-based)"},
        "t_s": {"type": "number", "description": "sim time of the tick, s"},
        "changes": {
            "type": "array",
            "description": "[node path, previous status, new status] of this tick",
            "items": {"type": "array", "items": {"type": "string"}},
        },
        "status": {
            "type": "object",
            "description": "node path -> status after this tick",
            "additionalProperties": {"type": "string"},
        },
        "tree": {"type": "array", "items": {"type": "string"}},
    },
}


class BtTraceError(VinenavError):
    """A ``/bt/trace`` message that is not the trace's JSON."""


class BtState:
    """Status of every node of one tree, updated from trace messages."""

    def __init__(self, node_paths: Iterable[str] = ()) -> None:
        self._status: dict[str, str] = dict.fromkeys(node_paths, IDLE)

    @property
    def status(self) -> dict[str, str]:
        """Node path → status now."""
        return dict(self._status)

    def apply(self, trace_text: str) -> dict[str, Any]:
        """Fold one trace message in; returns the full-state message (module docstring)."""
        try:
            trace = json.loads(trace_text)
            tick, t_s = int(trace["tick"]), float(trace["t_s"])
            changes = [(str(p), str(a), str(b)) for p, a, b in trace["changes"]]
        except (ValueError, KeyError, TypeError) as err:
            raise BtTraceError(f"/bt/trace: not a tick trace: {trace_text[:80]!r}") from err
        for path, _previous, current in changes:
            self._status[path] = current
        return {
            "tick": tick,
            "t_s": t_s,
            "changes": [list(c) for c in changes],
            "status": dict(self._status),
            "tree": self.drawing(),
        }

    def drawing(self) -> list[str]:
        """One line per node: its name indented by depth, then its status."""
        paths = list(self._status)
        root_depth = min((p.count("/") for p in paths), default=0)
        return [
            f"{'  ' * (p.count('/') - root_depth)}{p.rsplit('/', 1)[-1]}  {s}"
            for p, s in self._status.items()
        ]
