"""Scripted leaves and small helpers shared by the bt tests."""

from __future__ import annotations

from typing import ClassVar

from vinenav.bt import (
    BtContext,
    BtNode,
    BtTree,
    NodeRegistry,
    Port,
    Status,
    default_registry,
    input_port,
    load_tree,
)
from vinenav.core.clock import Clock

S = Status.SUCCESS
F = Status.FAILURE
R = Status.RUNNING
I = Status.INVALID  # noqa: E741 - the py_trees table letter

_LETTER = {"S": S, "F": F, "R": R}


class Scripted(BtNode):
    """A leaf that returns its ``script`` one letter per tick (S/F/R), repeating the last.

    The script restarts on every activation; ``events`` (shared, in ``log``) records
    ``start``/``halt`` as BT.CPP's StatefulActionNode would call onStart/onHalted.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("script", str, default="S", description="letters S/F/R"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self.ticks = 0
        self.starts = 0
        self.halts = 0
        self._step = 0
        self.log: list[tuple[str, str]] | None = None

    def initialise(self) -> None:
        self._step = 0
        self.starts += 1
        if self.log is not None:
            self.log.append(("start", self.name))

    def update(self) -> Status:
        script = str(self.get_input("script"))
        letter = script[min(self._step, len(script) - 1)]
        self._step += 1
        self.ticks += 1
        return _LETTER[letter]

    def on_halt(self) -> None:
        self.halts += 1
        if self.log is not None:
            self.log.append(("halt", self.name))


class Flag(BtNode):
    """A leaf whose status is set by the test (``flag.result = S``); counts ticks.

    ``queue`` (a list of statuses) is consumed first, one per tick, across
    activations (Nav2's RecoveryDummy ``returnSuccessOn``).
    """

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self.result = S
        self.queue: list[Status] = []
        self.ticks = 0
        self.starts = 0
        self.halts = 0

    def initialise(self) -> None:
        self.starts += 1

    def update(self) -> Status:
        self.ticks += 1
        if self.queue:
            return self.queue.pop(0)
        return self.result

    def on_halt(self) -> None:
        self.halts += 1


def registry() -> NodeRegistry:
    """The default registry plus the test leaves."""
    reg = default_registry()
    reg.register(Scripted)
    reg.register(Flag)
    return reg


def wrap(body: str) -> str:
    """A one-tree BT.CPP 4 document around ``body``."""
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


def build(body: str, clock: Clock | None = None) -> tuple[BtTree, Clock]:
    """Load ``body`` as the main tree and set it up on ``clock``."""
    clock = clock or Clock()
    tree = load_tree(wrap(body), registry())
    tree.setup(BtContext(clock=clock))
    return tree, clock


def leaf(tree: BtTree, name: str) -> Flag:
    """The Flag leaf named ``name``."""
    node = tree.find(name)
    assert isinstance(node, Flag)
    return node


def statuses(tree: BtTree, *names: str) -> list[Status]:
    """Current statuses of the named nodes."""
    return [tree.find(n).status for n in names]
