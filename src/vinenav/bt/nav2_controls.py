"""Nav2 Humble control nodes: PipelineSequence, RecoveryNode, RoundRobin (DESIGN.md §6).

Semantics read from ``nav2_behavior_tree/plugins/control`` (Humble); the NavBT of
Fig. 3.5 is built from them.
"""

from __future__ import annotations

from typing import ClassVar

from vinenav.bt.controls import TickGen
from vinenav.bt.errors import PortError
from vinenav.bt.node import BtControl, Status
from vinenav.bt.ports import Port, input_port

_S = Status.SUCCESS
_F = Status.FAILURE
_R = Status.RUNNING


class PipelineSequence(BtControl):
    """Tick every child from the first on each tick, keeping earlier ones alive (Nav2).

    A child returning RUNNING at or beyond the furthest child reached so far makes
    the node RUNNING; an earlier RUNNING child (e.g. a RateController between
    periods) lets the tick go on to the next child. FAILURE of any child halts all
    and fails; SUCCESS when the last child succeeds (all are then halted).
    """

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self.last_child_ticked = 0

    def tick_children(self) -> TickGen:
        for index, child in enumerate(self.children):
            yield from child.tick()
            status: Status = child.status
            if status is _F:
                self.last_child_ticked = 0
                return _F
            if status is _R and index >= self.last_child_ticked:
                self.last_child_ticked = index
                return _R
        self.last_child_ticked = 0
        return _S

    def on_halt(self) -> None:
        """Halting restarts the pipeline."""
        self.last_child_ticked = 0


class RecoveryNode(BtControl):
    """Run child 0; on its FAILURE run the recovery child 1 and retry, in the same tick (Nav2).

    Port ``number_of_retries`` (default 1). SUCCESS when child 0 succeeds; FAILURE
    when the recovery fails or child 0 failed after ``number_of_retries`` recoveries;
    RUNNING while either child runs.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("number_of_retries", int, default=1, description="recoveries before failing"),
    )
    MIN_CHILDREN: ClassVar[int] = 2
    MAX_CHILDREN: ClassVar[int | None] = 2

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self.current_index = 0
        self.retry_count = 0

    def check(self) -> None:
        """A literal retry count must not be negative."""
        binding = self._binding("number_of_retries")
        if binding.key is None and int(binding.value) < 0:
            raise PortError(f"number_of_retries must be >= 0, got {binding.value}")

    def tick_children(self) -> TickGen:
        retries = int(self.get_input("number_of_retries"))
        main, recovery = self.children
        while self.current_index < 2 and self.retry_count <= retries:
            if self.current_index == 0:
                yield from main.tick()
                status: Status = main.status
                if status is _S:
                    self._reset()
                    return _S
                if status is _R:
                    return _R
                if self.retry_count < retries:
                    self.halt_child(0)
                    self.current_index = 1
                    continue
                self._reset()
                return _F
            yield from recovery.tick()
            status = recovery.status
            if status is _S:
                self.halt_child(1)
                self.retry_count += 1
                self.current_index = 0
                continue
            if status is _R:
                return _R
            self._reset()
            return _F
        self._reset()
        return _F

    def _reset(self) -> None:
        self.current_index = 0
        self.retry_count = 0

    def on_halt(self) -> None:
        """Halting forgets the retries."""
        self._reset()


class RoundRobin(BtControl):
    """Tick one child per activation, moving on after each completion; wraps around (Nav2 Humble).

    FAILURE of the current child moves to the next one in the same tick; SUCCESS
    returns SUCCESS and the next activation starts at the following child; FAILURE
    when every child failed in turn; RUNNING while the current child runs. The
    position survives SUCCESS but is reset to child 0 by a halt (as in Humble).
    """

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self.current_index = 0
        self.failed_children = 0

    def tick_children(self) -> TickGen:
        children = self.children
        count = len(children)
        while self.failed_children < count:
            child = children[self.current_index]
            yield from child.tick()
            status: Status = child.status
            if status is _R:
                return _R
            self.current_index = (self.current_index + 1) % count
            if status is _S:
                self.failed_children = 0
                return _S
            self.failed_children += 1
        self.on_halt()
        return _F

    def on_halt(self) -> None:
        """Humble's ``halt()`` resets the position and the failure count."""
        self.current_index = 0
        self.failed_children = 0
