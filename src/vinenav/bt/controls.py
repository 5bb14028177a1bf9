"""BT.CPP 4 control nodes: Sequence, Fallback, their reactive and memory variants, Parallel.

Semantics read from BehaviorTree.CPP 4.8 (DESIGN.md §6); INVALID plays IDLE.

* ``Sequence`` / ``Fallback`` resume at the RUNNING child; a FAILURE (SUCCESS for
  Fallback) resets all children and the position.
* ``SequenceWithMemory`` keeps the position on FAILURE: the failed child is ticked
  again next time, earlier children are not re-run.
* ``ReactiveSequence`` / ``ReactiveFallback`` tick from child 0 on every tick; when a
  child is RUNNING every other child is halted.
* ``Parallel`` ticks every unfinished child; SUCCESS once ``success_count``
  children succeeded, FAILURE once ``failure_count`` failed or success became
  impossible (negative counts mean "all but |n|-1").
"""

from __future__ import annotations

from collections.abc import Generator
from typing import ClassVar

import py_trees

from vinenav.bt.errors import PortError
from vinenav.bt.node import BtControl, Status
from vinenav.bt.ports import Port, input_port

_S = Status.SUCCESS
_F = Status.FAILURE
_R = Status.RUNNING

TickGen = Generator[py_trees.behaviour.Behaviour, None, Status]


class Sequence(BtControl):
    """Tick children in order; resume at the RUNNING child (BT.CPP ``Sequence``).

    Returns SUCCESS when every child succeeded, FAILURE as soon as one fails (the
    children are reset and the next activation starts from child 0), RUNNING while
    a child runs.
    """

    _WIN: ClassVar[Status] = _F  # the child status that ends the loop early
    _MEMORY: ClassVar[bool] = False

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self.current_index = 0

    def initialise(self) -> None:
        """A fresh activation restarts from the first child (unless with memory)."""
        if not self._MEMORY:
            self.current_index = 0

    def tick_children(self) -> TickGen:
        children = self.children
        count = len(children)
        stop_on = self._WIN
        while self.current_index < count:
            child = children[self.current_index]
            yield from child.tick()
            status: Status = child.status
            if status is _R:
                return _R
            if status is stop_on:
                if self._MEMORY:
                    self.halt_children(self.current_index)
                else:
                    self.current_index = 0
                return status
            self.current_index += 1
        self.current_index = 0
        return _F if stop_on is _S else _S

    def on_halt(self) -> None:
        """BT.CPP resets the position on halt (also ``SequenceWithMemory``)."""
        self.current_index = 0


class Fallback(Sequence):
    """Tick children in order until one succeeds; resume at the RUNNING child (BT.CPP ``Fallback``).

    Returns SUCCESS as soon as a child succeeds, FAILURE when all failed, RUNNING while
    a child runs.
    """

    _WIN: ClassVar[Status] = _S


class SequenceWithMemory(Sequence):
    """After a FAILURE, resume at the failed child (BT.CPP ``SequenceWithMemory``).

    Children that already succeeded are not ticked again until the sequence completes
    or is halted.
    """

    _MEMORY: ClassVar[bool] = True

    def on_halt(self) -> None:
        """BT.CPP 4 ``SequenceWithMemory::halt`` does not reset the position either."""


class ReactiveSequence(BtControl):
    """Tick every child from the first on each tick (BT.CPP ``ReactiveSequence``).

    FAILURE as soon as a child fails, SUCCESS when all succeed; when a child is
    RUNNING, all the other children are halted and the node returns RUNNING.
    """

    _STOP_ON: ClassVar[Status] = _F

    def tick_children(self) -> TickGen:
        children = self.children
        stop_on = self._STOP_ON
        for index, child in enumerate(children):
            yield from child.tick()
            status: Status = child.status
            if status is _R:
                for other in range(len(children)):
                    if other != index:
                        self.halt_child(other)
                return _R
            if status is stop_on:
                return status
        return _F if stop_on is _S else _S


class ReactiveFallback(ReactiveSequence):
    """Tick every child from the first, each tick, until one succeeds (BT.CPP).

    SUCCESS as soon as a child succeeds, FAILURE when all fail; a RUNNING child halts
    all the others and the node returns RUNNING.
    """

    _STOP_ON: ClassVar[Status] = _S


class Parallel(BtControl):
    """Tick all unfinished children every tick (BT.CPP 4 ``Parallel``).

    Ports: ``success_count`` (default -1 = all), ``failure_count`` (default 1).
    SUCCESS when ``success_count`` children succeeded; FAILURE when ``failure_count``
    failed or too few can still succeed; otherwise RUNNING. Completion halts the
    children still running.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port(
            "success_count", int, default=-1, description="children that must succeed; -1 = all"
        ),
        input_port("failure_count", int, default=1, description="failures that make the node fail"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._completed: set[int] = set()
        self._successes = 0
        self._failures = 0

    def _threshold(self, value: int) -> int:
        count = len(self.children)
        return max(count + value + 1, 0) if value < 0 else value

    def check(self) -> None:
        """The thresholds must be reachable with the number of children."""
        count = len(self.children)
        for port in ("success_count", "failure_count"):
            value = self.get_input(port) if not self._needs_blackboard(port) else None
            if value is not None and self._threshold(int(value)) > count:
                raise PortError(f"{port}={value} exceeds the {count} children")

    def _needs_blackboard(self, port: str) -> bool:
        return self._binding(port).key is not None

    def initialise(self) -> None:
        """A fresh activation forgets which children finished."""
        self._clear()

    def _clear(self) -> None:
        self._completed.clear()
        self._successes = 0
        self._failures = 0

    def tick_children(self) -> TickGen:
        children = self.children
        count = len(children)
        need_success = self._threshold(int(self.get_input("success_count")))
        need_failure = self._threshold(int(self.get_input("failure_count")))
        for index, child in enumerate(children):
            if index not in self._completed:
                yield from child.tick()
                status: Status = child.status
                if status is _S:
                    self._completed.add(index)
                    self._successes += 1
                elif status is _F:
                    self._completed.add(index)
                    self._failures += 1
            if self._successes >= need_success:
                self._clear()
                return _S
            if count - self._failures < need_success or self._failures == need_failure:
                self._clear()
                return _F
        return _R

    def on_halt(self) -> None:
        """Halting forgets the finished children."""
        self._clear()
