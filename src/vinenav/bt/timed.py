"""Time-based decorators on the sim clock: Delay, Timeout (BT.CPP 4), RateController (Nav2).

BT.CPP and Nav2 use wall-clock timers; here every duration is measured on
``context.clock`` (integer nanoseconds), so a run is repeatable and can go much
faster than real time (DESIGN.md §1). A node "starts" on the first tick of an
activation; durations count from that tick.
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
_INVALID = Status.INVALID
_NS_PER_MS = 1_000_000


def _check_non_negative(node: BtDecorator, port: str) -> None:
    binding = node._binding(port)
    if binding.key is None and float(binding.value) < 0:
        raise PortError(f"{port} must be >= 0, got {binding.value}")


class Delay(BtDecorator):
    """RUNNING for ``delay_msec`` of sim time without ticking the child, then the child's status.

    The activation's first tick always returns RUNNING (as BT.CPP, whose timer
    fires after the tick), even for ``delay_msec=0``. When the child finishes, the
    next activation waits again.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("delay_msec", int, description="delay before ticking the child, ms (sim time)"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._started_ns: int | None = None

    def check(self) -> None:
        """``delay_msec`` must be >= 0."""
        _check_non_negative(self, "delay_msec")

    def tick_children(self) -> TickGen:
        now_ns = self.context.clock.now_ns
        if self._started_ns is None:
            self._started_ns = now_ns
            return _R
        if now_ns - self._started_ns < int(self.get_input("delay_msec")) * _NS_PER_MS:
            return _R
        child = self.children[0]
        yield from child.tick()
        status: Status = child.status
        if status is not _R:
            self._started_ns = None
        return status

    def on_halt(self) -> None:
        """Halting cancels the delay."""
        self._started_ns = None


class Timeout(BtDecorator):
    """Tick the child; halt it and FAIL when it is still RUNNING after ``msec`` of sim time.

    Otherwise returns the child's status. ``msec=0`` disables the timeout.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("msec", int, description="time allowed to the child, ms (sim time); 0 = none"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._started_ns: int | None = None

    def check(self) -> None:
        """``msec`` must be >= 0."""
        _check_non_negative(self, "msec")

    def tick_children(self) -> TickGen:
        now_ns = self.context.clock.now_ns
        limit_ns = int(self.get_input("msec")) * _NS_PER_MS
        child = self.children[0]
        if self._started_ns is None:
            self._started_ns = now_ns
        elif limit_ns > 0 and now_ns - self._started_ns >= limit_ns and child.status is _R:
            self.halt_child(0)
            self._started_ns = None
            return _F
        yield from child.tick()
        status: Status = child.status
        if status is not _R:
            self._started_ns = None
        return status

    def on_halt(self) -> None:
        """Halting cancels the timeout."""
        self._started_ns = None


class RateController(BtDecorator):
    """Tick the child at most at ``hz`` (Nav2 Humble ``RateController``).

    On entry (from INVALID/IDLE) the child is ticked at once; afterwards it is ticked
    while it is RUNNING, or when a period has elapsed since the last SUCCESS (or
    since entry). In between the node returns RUNNING. Returns the child's status
    when it is ticked.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port(
            "hz", float, default=10.0, description="maximum tick rate of the child, Hz (> 0)"
        ),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._start_ns = 0
        self._first_time = False

    def check(self) -> None:
        """``hz`` must be > 0."""
        binding = self._binding("hz")
        if binding.key is None and not float(binding.value) > 0:
            raise PortError(f"hz must be > 0, got {binding.value}")

    def tick_children(self) -> TickGen:
        now_ns = self.context.clock.now_ns
        if self._status is _INVALID:
            self._start_ns = now_ns
            self._first_time = True
        hz = float(self.get_input("hz"))
        if hz <= 0:
            raise self.error(f"hz must be > 0, got {hz}")
        child = self.children[0]
        elapsed_s = (now_ns - self._start_ns) / 1e9
        if self._first_time or child.status is _R or elapsed_s >= 1.0 / hz:
            self._first_time = False
            yield from child.tick()
            status: Status = child.status
            if status is _S:
                self._start_ns = now_ns
            return status
        return _R
