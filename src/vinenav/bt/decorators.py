"""BT.CPP 4 decorators without time: Inverter, ForceSuccess/Failure, Retry, Repeat, KeepRunning.

BT.CPP 4 returns RUNNING between two attempts of ``RetryUntilSuccessful`` /
``Repeat`` when the child finished within the tick, and relies on ``tickOnce()``
re-ticking the tree at once; here a bounded count loops within the same tick,
which is what a ``tickOnce()`` call observes, while the unbounded count (-1) yields
RUNNING after a child that started and finished in the same tick, as BT.CPP does,
so that a tick always ends (docs/decisions.md, "BT engine").
"""

from __future__ import annotations

from typing import ClassVar

from vinenav.bt.controls import TickGen
from vinenav.bt.errors import PortError
from vinenav.bt.node import BtDecorator, Status
from vinenav.bt.ports import Port, input_port

_S = Status.SUCCESS
_F = Status.FAILURE
_R = Status.RUNNING


class Inverter(BtDecorator):
    """SUCCESS ↔ FAILURE of the child; RUNNING passes through."""

    def tick_children(self) -> TickGen:
        child = self.children[0]
        yield from child.tick()
        status: Status = child.status
        if status is _S:
            return _F
        if status is _F:
            return _S
        return status


class ForceSuccess(BtDecorator):
    """SUCCESS whenever the child finishes; RUNNING while it runs."""

    def tick_children(self) -> TickGen:
        child = self.children[0]
        yield from child.tick()
        return _R if child.status is _R else _S


class ForceFailure(BtDecorator):
    """FAILURE whenever the child finishes; RUNNING while it runs."""

    def tick_children(self) -> TickGen:
        child = self.children[0]
        yield from child.tick()
        return _R if child.status is _R else _F


def _check_count(node: BtDecorator, port: str) -> None:
    binding = node._binding(port)
    if binding.key is None and (int(binding.value) < -1):
        raise PortError(f"{port} must be >= -1 (-1 = forever), got {binding.value}")


class RetryUntilSuccessful(BtDecorator):
    """Re-run a failing child up to ``num_attempts`` times (-1 = forever).

    SUCCESS as soon as the child succeeds; FAILURE after ``num_attempts`` failures;
    RUNNING while the child runs.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("num_attempts", int, description="attempts before failing; -1 = forever"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self.try_count = 0

    def check(self) -> None:
        """``num_attempts`` must be >= -1."""
        _check_count(self, "num_attempts")

    def tick_children(self) -> TickGen:
        attempts = int(self.get_input("num_attempts"))
        child = self.children[0]
        while self.try_count < attempts or attempts == -1:
            previous = child.status
            yield from child.tick()
            status: Status = child.status
            if status is _S:
                self.try_count = 0
                return _S
            if status is _R:
                return _R
            self.try_count += 1
            self.halt_child(0)
            if attempts == -1 and previous is not _R:
                return _R
        self.try_count = 0
        return _F

    def on_halt(self) -> None:
        """Halting forgets the attempts."""
        self.try_count = 0


class Repeat(BtDecorator):
    """Run the child ``num_cycles`` times while it succeeds (-1 = forever).

    SUCCESS after ``num_cycles`` successes; FAILURE as soon as the child fails;
    RUNNING while it runs. With -1, RUNNING also after each cycle that started and
    ended within the tick (so the tick ends).
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("num_cycles", int, description="repetitions; -1 = forever"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self.repeat_count = 0

    def check(self) -> None:
        """``num_cycles`` must be >= -1."""
        _check_count(self, "num_cycles")

    def tick_children(self) -> TickGen:
        cycles = int(self.get_input("num_cycles"))
        child = self.children[0]
        while self.repeat_count < cycles or cycles == -1:
            previous = child.status
            yield from child.tick()
            status: Status = child.status
            if status is _F:
                self.repeat_count = 0
                return _F
            if status is _R:
                return _R
            self.repeat_count += 1
            self.halt_child(0)
            if cycles == -1 and previous is not _R:
                return _R
        self.repeat_count = 0
        return _S

    def on_halt(self) -> None:
        """Halting forgets the cycles done."""
        self.repeat_count = 0


class KeepRunningUntilFailure(BtDecorator):
    """RUNNING while the child succeeds or runs; FAILURE when it fails."""

    def tick_children(self) -> TickGen:
        child = self.children[0]
        yield from child.tick()
        status: Status = child.status
        if status is _F:
            return _F
        if status is _S:
            self.halt_child(0)
        return _R
