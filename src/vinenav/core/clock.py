"""The simulation clock: the only source of time in vinenav.

Time is kept as integer nanoseconds so that schedules of 50 Hz, 40 Hz, 20 Hz ...
line up exactly and the same seed gives the same run, bit for bit (DESIGN.md §1).
Nothing in the stack reads the wall clock.
"""

from __future__ import annotations

NS_PER_S = 1_000_000_000


class ClockError(ValueError):
    """Raised when time would run backwards."""


class Clock:
    """Monotonic simulated time, advanced only by its owner (the executor)."""

    __slots__ = ("_now_ns",)

    def __init__(self, start_ns: int = 0) -> None:
        if start_ns < 0:
            raise ClockError(f"clock start must be >= 0 ns, got {start_ns}")
        self._now_ns = int(start_ns)

    @property
    def now_ns(self) -> int:
        """Current sim time in integer nanoseconds."""
        return self._now_ns

    @property
    def now_s(self) -> float:
        """Current sim time in seconds."""
        return self._now_ns / NS_PER_S

    def advance_to(self, t_ns: int) -> None:
        """Move time forward to ``t_ns``; moving backwards is an error."""
        if t_ns < self._now_ns:
            raise ClockError(f"time cannot go back from {self._now_ns} ns to {t_ns} ns")
        self._now_ns = int(t_ns)

    def advance(self, dt_s: float) -> None:
        """Move time forward by ``dt_s`` seconds (rounded to the nanosecond)."""
        self.advance_to(self._now_ns + round(dt_s * NS_PER_S))


def seconds_to_ns(t_s: float) -> int:
    """Convert seconds to integer nanoseconds (rounded)."""
    return round(t_s * NS_PER_S)
