"""``BtTree``: a loaded tree with its blackboard, tick loop, halt and tick trace.

The trace records, for every tick in which something changed, the sim time and
every status transition in the order it happened, resets to INVALID (BT.CPP IDLE)
included, as BT.CPP's status-change loggers do; the recorder and the tests
consume it.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from vinenav.bt.blackboard import Blackboard
from vinenav.bt.context import BtContext
from vinenav.bt.errors import TreeError
from vinenav.bt.node import BtNode, NodeKind, Status

#: Ticks with changes kept in :attr:`BtTree.trace` by default (≈ 3 h at 10 Hz).
DEFAULT_TRACE_LIMIT = 100_000

_STATUS_MARK = {
    Status.SUCCESS: "✔",
    Status.FAILURE: "✘",
    Status.RUNNING: "⟳",
    Status.INVALID: "·",
}


@dataclass(frozen=True, slots=True)
class StatusChange:
    """One node whose status changed during a tick."""

    node_path: str
    previous: Status
    current: Status


@dataclass(frozen=True, slots=True)
class TickRecord:
    """The changes of one tick: tick number (1-based), sim time, changed nodes."""

    tick: int
    t_s: float
    changes: tuple[StatusChange, ...]


class BtTree:
    """A validated tree ready to be set up and ticked."""

    def __init__(
        self,
        root: BtNode,
        blackboard: Blackboard,
        *,
        name: str,
        file: str | None = None,
        tree_ids: tuple[str, ...] = (),
        trace_limit: int = DEFAULT_TRACE_LIMIT,
        notes: tuple[str, ...] = (),
    ) -> None:
        self.root = root
        self.blackboard = blackboard
        self.name = name
        self.file = file
        self.tree_ids = tree_ids
        #: One-line notes of the loader (deprecated BT.CPP 3 names), ``file:line: ...``.
        self.notes = notes
        self.tick_count = 0
        self.trace: deque[TickRecord] = deque(maxlen=trace_limit)
        self.nodes: tuple[BtNode, ...] = tuple(_preorder(root))
        self._sink: list[tuple[BtNode, Status, Status]] = []
        for node in self.nodes:
            node._trace_sink = self._sink
        self._context: BtContext | None = None

    @property
    def context(self) -> BtContext | None:
        """The context given to :meth:`setup` (``None`` before)."""
        return self._context

    def setup(self, context: BtContext) -> None:
        """Hand ``context`` to every node (root first); required before :meth:`tick`."""
        if context.blackboard is None:
            context = context.with_blackboard(self.blackboard)
        for node in self.nodes:
            node.setup(context=context)
        self._context = context

    def tick(self) -> Status:
        """Tick the root once (BT.CPP ``tickExactlyOnce``); returns its status.

        A root that finished is reset to INVALID (IDLE) afterwards, as BT.CPP does, so
        the next tick starts a new activation. Appends to :attr:`trace`.
        """
        context = self._context
        if context is None:
            raise TreeError("tick() before setup(context)", file=self.file, node_path=self.name)
        if self._sink:
            self._record(context.clock.now_s)  # transitions made between ticks (e.g. a halt)
        root = self.root
        for _ in root.tick():
            pass
        status: Status = root.status
        if status is not Status.RUNNING:
            root.status = Status.INVALID  # BT.CPP tickRoot: a finished root is reset to IDLE
        self.tick_count += 1
        self._record(context.clock.now_s)
        return status

    def halt(self) -> None:
        """Halt the tree (BT.CPP ``haltTree``): every RUNNING node is halted."""
        self.root.halt()
        if self._context is not None:
            self._record(self._context.clock.now_s)

    def _record(self, t_s: float) -> None:
        sink = self._sink
        if sink:
            changes = tuple(StatusChange(node.node_path, old, new) for node, old, new in sink)
            sink.clear()
            self.trace.append(TickRecord(self.tick_count, t_s, changes))

    def find(self, name_or_path: str) -> BtNode:
        """The node with this path, or the only node with this name."""
        matches = [n for n in self.nodes if name_or_path in (n.node_path, n.name)]
        exact = [n for n in matches if n.node_path == name_or_path]
        if exact:
            return exact[0]
        if len(matches) != 1:
            raise TreeError(f"{len(matches)} nodes match {name_or_path!r}", file=self.file)
        return matches[0]

    def show(self, *, statuses: bool = False) -> str:
        """The tree drawn with unicode box characters (IDs, names, port values)."""
        lines = [f"{self.name}" + (f"  ({self.file})" if self.file else "")]
        _draw(self.root, "", True, lines, statuses)
        return "\n".join(lines)


def _preorder(node: BtNode) -> list[BtNode]:
    """``node`` and its descendants, parents before children (XML order)."""
    found = [node]
    for child in node.children:
        if isinstance(child, BtNode):
            found.extend(_preorder(child))
    return found


def _label(node: BtNode, statuses: bool) -> str:
    node_id = node.xml_tag
    if node.KIND is NodeKind.SUBTREE:
        tree_id = getattr(node, "tree_id", "")
        text = f"SubTree {tree_id}" + (f' "{node.name}"' if node.name != tree_id else "")
    else:
        text = node_id + (f' "{node.name}"' if node.name != node_id else "")
    ports = node.port_text()
    if ports:
        text += f"  [{ports}]"
    if statuses:
        text = f"{_STATUS_MARK[node.status]} {text}"
    return text


def _draw(node: BtNode, prefix: str, last: bool, lines: list[str], statuses: bool) -> None:
    lines.append(prefix + ("└── " if last else "├── ") + _label(node, statuses))
    children = [c for c in node.children if isinstance(c, BtNode)]
    child_prefix = prefix + ("    " if last else "│   ")
    for index, child in enumerate(children):
        _draw(child, child_prefix, index == len(children) - 1, lines, statuses)
