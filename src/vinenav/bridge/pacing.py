"""Running the deterministic executor on wall time (or on ``/clock``), and measuring it.

In a mission the executor jumps from one due task to the next as fast as it can
(DESIGN.md §1). On the wire the stack must keep the robot's pace: a
:class:`PacedLoop` repeatedly takes the samples waiting in DDS, runs every task
due up to *now* of a :class:`TimeSource`, and sleeps ``loop_period_s``. The stack
still reads only its injected :class:`~vinenav.core.clock.Clock`; this module is
the one place that reads the wall clock.

- :class:`WallTime`: now = ``time_scale`` × the monotonic time since start; ROS
  stamps are the system time at start plus stack time (as ``rclcpp``'s ROS time
  without ``use_sim_time``).
- :class:`SimTime`: now = the newest ``/clock`` (``use_sim_time``), stack time 0 at
  the first one received.

:class:`RateMonitor` adds a task just before a periodic task of the stack (same
rate, priority − 1) and records, at each of its calls, how late on the time
source it ran: the lateness of the task it precedes. ``period_jitter_s`` is the
spread of the intervals between two calls.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from cyclonedds.sub import DataReader

from vinenav.bridge import idl
from vinenav.bridge.codec import TimeBase
from vinenav.bridge.transport import take_samples
from vinenav.core.clock import NS_PER_S, Clock
from vinenav.core.executor import Executor


class WallTime:
    """Stack time from the monotonic clock, ``time_scale`` × faster; ROS time base at start."""

    def __init__(self, time_scale: float = 1.0) -> None:
        self.time_scale = time_scale
        self._start_ns = time.monotonic_ns()
        self.time_base = TimeBase(time.time_ns())

    @property
    def ready(self) -> bool:
        """Always: the wall clock runs from the start."""
        return True

    def poll(self) -> None:
        """Nothing to take: the wall clock is read on demand."""

    def restart(self) -> float:
        """Stack time 0 is now; ROS time of stack time 0 the system time now. Returns
        how far (s) stack time 0 moved: stamps converted before are that much late."""
        self._start_ns = time.monotonic_ns()
        origin_ns = time.time_ns()
        shift_ns = origin_ns - self.time_base.origin_ns
        self.time_base.origin_ns = origin_ns
        return shift_ns / NS_PER_S

    def now_s(self) -> float:
        """Stack time now (s)."""
        return self.time_scale * (time.monotonic_ns() - self._start_ns) / NS_PER_S


class SimTime:
    """Stack time from ``/clock`` (``use_sim_time``): 0 at the first message."""

    def __init__(self, reader: DataReader[Any]) -> None:
        self._reader = reader
        self.time_base = TimeBase(0)
        self._latest_ns: int | None = None
        self._heard_wall_s: float | None = None

    @property
    def ready(self) -> bool:
        """True once a ``/clock`` message arrived."""
        return self._latest_ns is not None

    def poll(self) -> None:
        """Take the waiting ``/clock`` messages; time only moves forward."""
        for msg in take_samples(self._reader, idl.Clock):
            self._heard_wall_s = time.monotonic()
            ns = int(msg.clock.sec) * NS_PER_S + int(msg.clock.nanosec)
            if self._latest_ns is None:
                self.time_base.origin_ns = ns
                self._latest_ns = ns
            elif ns > self._latest_ns:
                self._latest_ns = ns

    def wall_age_s(self) -> float | None:
        """Wall seconds since the last ``/clock`` arrived (None: never). Sim time stands
        still when its source dies; the watchdog needs this to notice."""
        return None if self._heard_wall_s is None else time.monotonic() - self._heard_wall_s

    def restart(self) -> float:
        """Stack time 0 is the newest ``/clock``. Returns how far (s) stack time 0
        moved: stamps converted before are that much late."""
        if self._latest_ns is None:
            return 0.0
        shift_ns = self._latest_ns - self.time_base.origin_ns
        self.time_base.origin_ns = self._latest_ns
        return shift_ns / NS_PER_S

    def now_s(self) -> float:
        """Stack time of the newest ``/clock`` (0 before the first)."""
        if self._latest_ns is None:
            return 0.0
        return (self._latest_ns - self.time_base.origin_ns) / NS_PER_S


TimeSource = WallTime | SimTime


@dataclass
class RateMonitor:
    """Lateness of one periodic task on the time source (module docstring)."""

    name: str
    rate_hz: float
    source: TimeSource
    lateness_s: list[float] = field(default_factory=list)
    called_at_s: list[float] = field(default_factory=list)

    def attach(self, executor: Executor, priority: int) -> None:
        """Run just before the task of ``priority`` + 1 at the same rate and phase."""
        executor.add_task(f"bridge.timing.{self.name}", self.rate_hz, self._call, priority=priority)

    def _call(self, due_s: float) -> None:
        now = self.source.now_s()
        self.called_at_s.append(now)
        self.lateness_s.append(max(0.0, now - due_s))

    def summary(self) -> dict[str, float | int | str]:
        """calls, achieved rate, mean/max lateness and period jitter (s)."""
        n = len(self.called_at_s)
        out: dict[str, float | int | str] = {
            "task": self.name,
            "nominal_hz": self.rate_hz,
            "calls": n,
        }
        if n < 3:
            return out
        periods = [b - a for a, b in zip(self.called_at_s, self.called_at_s[1:], strict=False)]
        mean_p = sum(periods) / len(periods)
        var = sum((p - mean_p) ** 2 for p in periods) / (len(periods) - 1)
        late = sorted(self.lateness_s)
        out.update(
            achieved_hz=1.0 / mean_p if mean_p > 0 else math.inf,
            period_jitter_s=math.sqrt(var),
            lateness_mean_s=sum(late) / n,
            lateness_p99_s=late[min(n - 1, math.ceil(0.99 * n) - 1)],
            lateness_max_s=late[-1],
        )
        return out


def describe(summary: dict[str, float | int | str]) -> str:
    """One line of a :meth:`RateMonitor.summary`, in milliseconds."""
    if "achieved_hz" not in summary:
        return f"{summary['task']}: {summary['calls']} calls"

    def ms(key: str) -> str:
        return f"{float(summary[key]) * 1e3:.1f}"

    return (
        f"{summary['task']} {float(summary['nominal_hz']):g} Hz: {summary['calls']} calls, "
        f"{float(summary['achieved_hz']):.2f} Hz achieved, "
        f"period jitter {ms('period_jitter_s')} ms, "
        f"late mean {ms('lateness_mean_s')} / p99 {ms('lateness_p99_s')} / max "
        f"{ms('lateness_max_s')} ms"
    )


class PacedLoop:
    """Runs an executor against a time source until ``done()``."""

    def __init__(
        self,
        executor: Executor,
        clock: Clock,
        source: TimeSource,
        *,
        period_s: float,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.executor = executor
        self.clock = clock
        self.source = source
        self.period_s = period_s
        self._sleep = sleep

    def step(self, before: Callable[[], object], after: Callable[[float], object]) -> None:
        """One pass: take samples (``before``), ``after(now_s)`` on the time source's now
        (the watchdog: it judges silence before the tasks run), then the due tasks."""
        self.source.poll()
        before()
        now = self.source.now_s()
        after(now)
        if self.source.ready and now > self.clock.now_s:
            self.executor.run_until(now)

    def sleep(self) -> None:
        """Sleep one loop period."""
        self._sleep(self.period_s)

    def run(
        self,
        done: Callable[[], bool],
        before: Callable[[], object],
        after: Callable[[float], object],
    ) -> None:
        """Step and sleep until ``done()``."""
        while not done():
            self.step(before, after)
            self._sleep(self.period_s)


def wall_s() -> float:
    """Monotonic wall time (s), for start-up deadlines."""
    return time.monotonic()
