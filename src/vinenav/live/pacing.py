"""Pacing: sim time against the wall clock, outside the stack (DESIGN.md §1).

The stack never reads the wall clock; the live view waits *between* executor steps
so that sim time advances at ``pace`` sim seconds per wall second::

    wall_target(t_sim) = wall_0 + (t_sim − sim_0) / pace

:meth:`Pacer.wait_until` sleeps until ``wall_target`` (never when the run is behind).
A run more than ``max_lag_s`` behind its schedule (a loaded machine, a long GC pause)
restarts the schedule from the present instead of racing ahead to catch up, the way
a player skips rather than fast-forwards. Waiting only adds wall time: the sequence
of executor steps, hence the run and its metrics, is the same at any pace.
The wall clock and the sleep are injected (``time.monotonic``/``time.sleep`` in use,
fakes in the tests).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

WallClock = Callable[[], float]
Sleep = Callable[[float], None]


@dataclass(slots=True)
class PaceStats:
    """What the pacer did: wall time slept and schedule restarts."""

    slept_s: float = 0.0
    restarts: int = 0


class Pacer:
    """Holds sim time to ``pace`` × wall time; ``pace=None`` never waits (``--pace max``)."""

    def __init__(
        self, pace: float | None, *, wall_clock: WallClock, sleep: Sleep, max_lag_s: float = 1.0
    ) -> None:
        if pace is not None and not pace > 0.0:
            raise ValueError(f"pace must be > 0 (or None for max), got {pace}")
        self.pace = pace
        self.max_lag_s = max_lag_s
        self.stats = PaceStats()
        self._wall = wall_clock
        self._sleep = sleep
        self._anchor: tuple[float, float] | None = None  # (sim_0, wall_0)

    def restart(self, sim_s: float) -> None:
        """Anchor the schedule: ``sim_s`` is now (after a pause, a seek, a pace change)."""
        self._anchor = (sim_s, self._wall())

    def set_pace(self, pace: float | None, sim_s: float) -> None:
        """Change the pace from ``sim_s`` on."""
        self.pace = pace
        self.restart(sim_s)

    def wall_target(self, sim_s: float) -> float | None:
        """Wall time at which ``sim_s`` is due, or None when not paced or not anchored."""
        if self.pace is None or self._anchor is None:
            return None
        sim0, wall0 = self._anchor
        return wall0 + (sim_s - sim0) / self.pace

    def wait_until(self, sim_s: float) -> float:
        """Sleep until ``sim_s`` is due; returns the wall seconds slept (0 when behind)."""
        if self.pace is None:
            return 0.0
        if self._anchor is None:
            self.restart(sim_s)
            return 0.0
        sim0, wall0 = self._anchor
        delay = wall0 + (sim_s - sim0) / self.pace - self._wall()
        if delay < -self.max_lag_s:
            self.stats.restarts += 1
            self.restart(sim_s)
            return 0.0
        if delay <= 0.0:
            return 0.0
        self._sleep(delay)
        self.stats.slept_s += delay
        return delay
