"""A deterministic single-threaded executor: periodic tasks in sim time.

Tasks run at fixed rates (DESIGN.md §1: physics and EKF 50 Hz, LiDAR 10–40 Hz,
GNSS 5 Hz, controller and NavBT 20 Hz, main BT 10 Hz). Due times are integer
nanoseconds, so rates never drift against each other. Tasks due at the same
instant run in ascending ``priority``, then in the order they were added: the
simulator (priority 0) runs before sensors, sensors before the stack.

:meth:`Executor.profile` measures every callback with a timer the caller injects
(``vinenav run --profile`` passes the process CPU clock); the executor itself never
reads a clock other than the sim one.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable
from dataclasses import dataclass

from vinenav.core.clock import NS_PER_S, Clock
from vinenav.core.errors import VinenavError

TaskCallback = Callable[[float], None]


class ExecutorError(VinenavError):
    """A bad task definition (non-positive rate, duplicate name)."""


# A queue entry: (due_ns, priority, order, name). Plain tuples compare in C, far
# cheaper than an ordered dataclass; ``order`` is unique per task, so ``name`` never
# takes part in the comparison.
_Entry = tuple[int, int, int, str]


@dataclass(slots=True)
class _Task:
    name: str
    period_ns: int
    callback: TaskCallback
    priority: int
    order: int
    enabled: bool = True


@dataclass(slots=True)
class TaskTime:
    """What :meth:`Executor.profile` measured of one task."""

    calls: int = 0
    total_s: float = 0.0
    """Sum of the timer's increments over the task's callbacks (s of that timer)."""


class Executor:
    """Runs periodic callbacks ``callback(now_s)`` against one :class:`Clock`."""

    def __init__(self, clock: Clock) -> None:
        self.clock = clock
        self._tasks: dict[str, _Task] = {}
        self._queue: list[_Entry] = []
        self._order = 0
        self._timer: Callable[[], float] | None = None
        self._times: dict[str, TaskTime] = {}

    def profile(self, timer: Callable[[], float]) -> None:
        """From now on, time every callback with ``timer`` (seconds, e.g. CPU time)."""
        self._timer = timer

    def task_times(self) -> dict[str, TaskTime]:
        """Calls and time of each task since :meth:`profile`, in the order first run."""
        return {name: TaskTime(t.calls, t.total_s) for name, t in self._times.items()}

    def add_task(
        self,
        name: str,
        rate_hz: float,
        callback: TaskCallback,
        *,
        priority: int = 50,
        first_at_s: float | None = None,
    ) -> None:
        """Run ``callback`` every 1/``rate_hz`` s, first at ``first_at_s`` (default: now)."""
        if not rate_hz > 0.0:
            raise ExecutorError(f"task {name!r}: rate must be > 0 Hz, got {rate_hz}")
        if name in self._tasks:
            raise ExecutorError(f"task {name!r} already exists")
        period_ns = round(NS_PER_S / rate_hz)
        task = _Task(name, period_ns, callback, priority, self._order)
        self._order += 1
        self._tasks[name] = task
        first_ns = self.clock.now_ns if first_at_s is None else round(first_at_s * NS_PER_S)
        heapq.heappush(self._queue, (first_ns, priority, task.order, name))

    def remove_task(self, name: str) -> None:
        """Stop running ``name``."""
        self._tasks.pop(name, None)

    def has_task(self, name: str) -> bool:
        """True if a task of that name is scheduled."""
        return name in self._tasks

    def run_until(self, t_s: float) -> None:
        """Run every task due up to and including ``t_s``; the clock ends at ``t_s``."""
        end_ns = round(t_s * NS_PER_S)
        queue = self._queue
        while queue and queue[0][0] <= end_ns:
            self._run_next()
        if end_ns > self.clock.now_ns:
            self.clock.advance_to(end_ns)

    def run_for(self, duration_s: float) -> None:
        """Run for ``duration_s`` seconds of sim time."""
        self.run_until(self.clock.now_s + duration_s)

    def spin_until(
        self, done: Callable[[], bool], *, timeout_s: float, check_hz: float = 10.0
    ) -> bool:
        """Run until ``done()`` is true (checked at ``check_hz``) or ``timeout_s`` elapses.

        Returns whether ``done()`` became true.
        """
        deadline_s = self.clock.now_s + timeout_s
        step_s = 1.0 / check_hz
        while self.clock.now_s < deadline_s - 1e-12:
            if done():
                return True
            self.run_until(min(self.clock.now_s + step_s, deadline_s))
        return done()

    def _run_next(self) -> None:
        due_ns, priority, order, name = heapq.heappop(self._queue)
        task = self._tasks.get(name)
        if task is None or task.order != order:
            return
        self.clock.advance_to(due_ns)
        heapq.heappush(self._queue, (due_ns + task.period_ns, priority, order, name))
        timer = self._timer
        if timer is None:
            task.callback(self.clock.now_s)
            return
        t0 = timer()
        task.callback(self.clock.now_s)
        spent = self._times.get(name)
        if spent is None:
            spent = self._times[name] = TaskTime()
        spent.calls += 1
        spent.total_s += timer() - t0
